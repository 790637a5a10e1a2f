//! Samples encoded on the log's writer thread (`LogWriter::put_sample`): the file is the
//! one in-line encoding writes, byte for byte (sequence numbers included); used samples
//! come back for reuse; an encoding error stops the log like a write error and names the
//! file and the encoder's message.

use flexvd_files::log::{
    Channel, DeferredSample, LogError, LogWriter, Messages, RunStatus, read_log,
};
use serde_json::{Value, json};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

const CHANNELS: [Channel; 3] = [Channel::State, Channel::Energy, Channel::Diagnostics];

fn body(ch: Channel, t: f64) -> Value {
    json!({"t": t, "channel": ch.topic(), "x": [t.sin(), t.cos(), 1e3 * t, -0.0]})
}

/// A sample of the test: its messages are `body` per channel; `fail` makes it refuse.
#[derive(Debug, Default)]
struct Rec {
    t: f64,
    fail: bool,
    /// How often this box has been filled (reuse shows as > 1).
    uses: usize,
}

impl DeferredSample for Rec {
    fn encode(&self, out: &mut Messages) -> Result<(), String> {
        if self.fail {
            return Err("the test's sample refuses to encode".into());
        }
        for ch in CHANNELS {
            out.push_with(ch, self.t, |b| serde_json::to_writer(b, &body(ch, self.t)))
                .map_err(|e| e.to_string())?;
        }
        Ok(())
    }
}

fn create(dir: &Path) -> (PathBuf, LogWriter) {
    let path = dir.join("run.mcap");
    let meta = vec![(
        "model",
        BTreeMap::from([("k".to_string(), "v".to_string())]),
    )];
    let mut w = LogWriter::create(&path, "test", &meta).unwrap();
    // A message outside the samples first, as the road profile is.
    w.put(Channel::RoadProfile, 0.0, &json!({"x": [0.0, 1.0]}))
        .unwrap();
    (path, w)
}

/// `n` samples, encoded in line or deferred; returns the final file's bytes and the most
/// uses any reused sample box saw.
fn write(dir: &Path, n: usize, deferred: bool) -> (Vec<u8>, usize) {
    let (_, mut w) = create(dir);
    let mut most_uses = 0;
    for k in 0..n {
        let t = k as f64 * 0.005;
        if deferred {
            let mut rec = w.spare_sample::<Rec>().unwrap_or_default();
            rec.t = t;
            rec.uses += 1;
            most_uses = most_uses.max(rec.uses);
            w.put_sample(rec);
        } else {
            for ch in CHANNELS {
                w.put(ch, t, &body(ch, t)).unwrap();
            }
        }
        w.end_sample().unwrap();
    }
    let at = w
        .finish(n as f64 * 0.005, RunStatus::Completed, "")
        .unwrap();
    (std::fs::read(at).unwrap(), most_uses)
}

#[test]
fn deferred_samples_give_the_in_line_file_byte_for_byte() {
    let (a, b) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    // 250 samples: three flushes, many hand-overs, several chunks.
    let (inline, _) = write(a.path(), 250, false);
    let (deferred, most_uses) = write(b.path(), 250, true);
    assert!(inline == deferred, "the files differ");
    let log = read_log(&b.path().join("run.mcap")).unwrap();
    assert_eq!(log.messages["/state"].len(), 250);
    // The writer thread hands used samples back (it runs ahead of the 32 queued at most,
    // so over 250 samples some box is reused; how often depends on the scheduling).
    assert!(most_uses > 1, "no sample box came back for reuse");
}

#[test]
fn an_encoding_error_stops_the_log_and_names_file_and_cause() {
    let dir = tempfile::tempdir().unwrap();
    let (path, mut w) = create(dir.path());
    let mut err = None;
    for k in 0..200 {
        let rec = Box::new(Rec {
            t: k as f64 * 0.005,
            fail: k == 20,
            uses: 0,
        });
        w.put_sample(rec);
        if let Err(e) = w.end_sample() {
            err = Some(e);
            break;
        }
    }
    // The error comes back at a later hand-over, or at the latest from `finish`.
    let err = match err {
        Some(e) => {
            drop(w);
            e
        }
        None => w
            .finish(1.0, RunStatus::Completed, "")
            .expect_err("the encoding error must stop the log"),
    };
    match &err {
        LogError::Encode { path: p, message } => {
            assert_eq!(p, &dir.path().join("run.mcap.partial"));
            assert!(message.contains("refuses to encode"), "{message}");
        }
        other => panic!("expected an encoding error, got {other:?}"),
    }
    let text = err.to_string();
    assert!(text.contains("run.mcap.partial"), "{text}");
    // The complete log was never written; the samples before the bad one are in the
    // partial one, whole, and nothing after them.
    assert!(!path.exists());
    let log = read_log(&dir.path().join("run.mcap.partial")).unwrap();
    assert_eq!(log.messages["/state"].len(), 20);
    assert_eq!(log.messages["/diagnostics"].len(), 20);
}

/// Live instances of `Counted` (only the test below makes them).
static LIVE: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);

struct Counted;

impl Counted {
    fn new() -> Box<Self> {
        LIVE.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
        Box::new(Counted)
    }
}

impl Drop for Counted {
    fn drop(&mut self) {
        LIVE.fetch_sub(1, std::sync::atomic::Ordering::SeqCst);
    }
}

impl DeferredSample for Counted {
    fn encode(&self, out: &mut Messages) -> Result<(), String> {
        out.push_with(Channel::Energy, 0.0, |b| {
            serde_json::to_writer(b, &json!({"t": 0.0}))
        })
        .map_err(|e| e.to_string())
    }
}

#[test]
fn used_samples_nobody_takes_back_are_dropped_not_kept() {
    use flexvd_files::log::writer::{HAND_OVER_EVERY, QUEUED_SAMPLES, SPARE_SAMPLES};
    let dir = tempfile::tempdir().unwrap();
    let (_, mut w) = create(dir.path());
    let mut most = 0;
    for _ in 0..3000 {
        w.put_sample(Counted::new());
        w.end_sample().unwrap();
        most = most.max(LIVE.load(std::sync::atomic::Ordering::SeqCst));
    }
    // Alive at any time: the spares kept, the batches queued (QUEUED_SAMPLES), the one the
    // writer thread is working through and the one being handed over or filled (a batch
    // each); without the bound all 3000 would be kept.
    let bound = SPARE_SAMPLES + QUEUED_SAMPLES + 2 * HAND_OVER_EVERY;
    assert!(
        most <= bound,
        "{most} samples alive, at most {bound} expected"
    );
    w.finish(15.0, RunStatus::Completed, "").unwrap();
    assert_eq!(LIVE.load(std::sync::atomic::Ordering::SeqCst), 0);
}
