//! Writes a run log without ever destroying a previous one: the run writes `NAME.partial`
//! (e.g. `out/vdyn-damped.mcap.partial`), holding an advisory lock on it (fs4) so a second
//! process writing the same output is refused instead of interleaving; a completed run
//! renames it over `NAME` after syncing it to disk. A failed or interrupted run is finalized
//! (summary, footer) but stays `NAME.partial`, so the previous complete `NAME` survives;
//! a killed run leaves `NAME.partial` with every flushed chunk readable.
//!
//! Chunks are zstd-compressed (level [`ZSTD_LEVEL`]), at most [`CHUNK_SIZE`], and flushed every [`FLUSH_EVERY`]
//! samples so that a killed run loses at most that much (plus the samples still queued
//! for the writer thread, at most [`QUEUED_SAMPLES`], and those not yet handed over, fewer
//! than [`HAND_OVER_EVERY`]).
//!
//! The MCAP records are written on a writer thread: the run hands over the samples'
//! encoded messages and goes on (mcap's chunk writing and the copy into zstd's input were
//! ~7 % of the run's thread), and zstd compresses there too, without worker threads. The
//! records, their order and so the file's bytes are the same as when written in line. A
//! write error stops the thread; the run learns of it at the next samples it hands over,
//! with the error's cause, and the log keeps what was flushed.
//!
//! A run's output samples can also be handed over unencoded ([`LogWriter::put_sample`]:
//! a [`DeferredSample`] holds the sample's numbers and encodes its messages on the writer
//! thread). The encoding then leaves the run's thread as well (the paper run's JSON
//! encoding was ~13 % of it); the used samples come back for reuse
//! ([`LogWriter::spare_sample`]). Sequence numbers are counted on the writer thread, in
//! the order the messages are written, so the file's bytes do not depend on where the
//! messages were encoded.

use super::channels::{CHANNELS, Channel, RunStatus};
use super::error::LogError;
use super::proto;
use super::sink::PositionedFile;
use mcap::records::{MessageHeader, Metadata};
use serde::Serialize;
use serde_json::json;
use std::any::Any;
use std::collections::BTreeMap;
use std::fs::{File, OpenOptions};
use std::path::{Path, PathBuf};
use std::sync::mpsc::{Receiver, SyncSender, sync_channel};
use std::thread::JoinHandle;

/// Samples between forced chunk flushes (0.5 s of simulated time at 200 Hz).
pub const FLUSH_EVERY: usize = 100;
/// zstd level of the chunks. Level 1 rather than zstd's default 3 (measured on the paper
/// run's log, 2026-12-15, `perf stat -r 10`: process CPU 107 -> 83 ms, wall 119 -> 100 ms,
/// file 1.43 -> 1.37 MB: on these JSON messages level 1 compresses as well and faster).
pub const ZSTD_LEVEL: u32 = 1;
/// Uncompressed chunk size at which the MCAP writer starts a new chunk [bytes].
pub const CHUNK_SIZE: u64 = 128 * 1024;

/// Samples handed to the writer thread and not yet written, at most (the run waits beyond).
pub const QUEUED_SAMPLES: usize = 32;
/// Samples per hand-over to the writer thread: each hand-over may wake the thread, a
/// system call that costs tens of microseconds on a virtual machine. A flush hands over at
/// once, so what a killed run loses stays bounded as before.
pub const HAND_OVER_EVERY: usize = 8;

/// Used deferred samples kept for reuse, at most: about as many as can be in flight (the
/// batches queued, the one being written, the one being filled), so that a run that takes
/// them back allocates no more after its first batches.
pub const SPARE_SAMPLES: usize = QUEUED_SAMPLES + 2 * HAND_OVER_EVERY + 1;

type McapWriter = mcap::Writer<PositionedFile>;

/// One output sample handed to the writer thread unencoded: it owns a copy of the numbers
/// its messages need and encodes them there ([`LogWriter::put_sample`]).
pub trait DeferredSample: Any + Send {
    /// Appends the sample's messages to `out`, in the order they are to be written. An
    /// error (the encoder's message) stops the log like a write error does.
    fn encode(&self, out: &mut Messages) -> Result<(), String>;
}

/// Encoded messages one after another in one reused buffer: each with its channel and
/// its simulated time [s].
#[derive(Debug, Default)]
pub struct Messages {
    bytes: Vec<u8>,
    list: Vec<(Channel, f64, std::ops::Range<usize>)>,
}

impl Messages {
    /// Forgets the messages (keeps the buffers).
    pub fn clear(&mut self) {
        self.bytes.clear();
        self.list.clear();
    }

    /// Appends one message that `write` encodes (the bytes of one object of the channel's
    /// schema). On an error nothing is appended.
    pub fn push_with<E>(
        &mut self,
        channel: Channel,
        t: f64,
        write: impl FnOnce(&mut Vec<u8>) -> Result<(), E>,
    ) -> Result<(), E> {
        let start = self.bytes.len();
        if let Err(e) = write(&mut self.bytes) {
            self.bytes.truncate(start);
            return Err(e);
        }
        self.list.push((channel, t, start..self.bytes.len()));
        Ok(())
    }

    /// The messages in order: channel, time [s], bytes.
    pub fn iter(&self) -> impl Iterator<Item = (Channel, f64, &[u8])> {
        self.list
            .iter()
            .map(|(c, t, r)| (*c, *t, &self.bytes[r.clone()]))
    }
}

/// A message's log and publish time [ns] for simulated time `t` [s].
fn time_ns(t: f64) -> u64 {
    (t.max(0.0) * 1e9).round() as u64
}

/// What the writer thread does, in order.
enum Job {
    Message {
        channel: Channel,
        ns: u64,
        data: Vec<u8>,
    },
    Sample(Box<dyn DeferredSample>),
    Flush,
}

/// The writer thread: it owns the MCAP writer until the log is finished or dropped.
struct Worker {
    tx: SyncSender<Vec<Job>>,
    handle: JoinHandle<Result<McapWriter, LogError>>,
}

impl Worker {
    fn spawn(
        mut w: McapWriter,
        partial: PathBuf,
        channels: [u16; CHANNELS.len()],
        spare: SyncSender<Box<dyn DeferredSample>>,
    ) -> Result<Self, LogError> {
        let (tx, rx) = sync_channel::<Vec<Job>>(QUEUED_SAMPLES.div_ceil(HAND_OVER_EVERY));
        let path = partial.clone();
        let handle = std::thread::Builder::new()
            .name("mcap-writer".into())
            .spawn(move || {
                let err = |e| LogError::from_mcap(&partial, "cannot write", e);
                let mut sequence = 0u32;
                let mut write = |w: &mut McapWriter, channel: Channel, ns: u64, data: &[u8]| {
                    sequence += 1;
                    w.write_to_known_channel(
                        &MessageHeader {
                            channel_id: channels[channel as usize],
                            sequence,
                            log_time: ns,
                            publish_time: ns,
                        },
                        data,
                    )
                };
                let mut messages = Messages::default();
                for batch in rx {
                    for job in batch {
                        match job {
                            Job::Message { channel, ns, data } => {
                                write(&mut w, channel, ns, &data).map_err(err)?
                            }
                            Job::Sample(sample) => {
                                messages.clear();
                                sample.encode(&mut messages).map_err(|message| {
                                    LogError::Encode {
                                        path: partial.clone(),
                                        message,
                                    }
                                })?;
                                for (channel, t, data) in messages.iter() {
                                    write(&mut w, channel, time_ns(t), data).map_err(err)?;
                                }
                                // Back for reuse, unless the run's end is full (a caller
                                // that takes none back) or gone: then it is dropped here.
                                let _ = spare.try_send(sample);
                            }
                            Job::Flush => w.flush().map_err(err)?,
                        }
                    }
                }
                Ok(w)
            })
            .map_err(|source| LogError::Io {
                path,
                action: "cannot start the log writer thread".into(),
                source,
            })?;
        Ok(Self { tx, handle })
    }

    /// Closes the queue and waits for the thread: the writer back, or the error that
    /// stopped it.
    fn join(self, partial: &Path) -> Result<McapWriter, LogError> {
        drop(self.tx);
        match self.handle.join() {
            Ok(r) => r,
            Err(_) => Err(LogError::Io {
                path: partial.to_owned(),
                action: "cannot write".into(),
                source: std::io::Error::other("the log writer thread panicked"),
            }),
        }
    }
}

/// `NAME.partial` beside `NAME`: where a run writes until it completes.
pub fn partial_path(path: &Path) -> PathBuf {
    let mut name = path.file_name().unwrap_or_default().to_os_string();
    name.push(".partial");
    path.with_file_name(name)
}

pub struct LogWriter {
    /// `None` after `finish`, or after the writer thread stopped on an error.
    worker: Option<Worker>,
    /// The messages not handed over yet (up to [`HAND_OVER_EVERY`] samples, and the
    /// current one's); the first `complete` of them are whole samples or messages of
    /// their own (what a dropped log still writes).
    batch: Vec<Job>,
    complete: usize,
    /// The `.partial` file's handle that holds the lock (the writer has a duplicate).
    lock: File,
    path: PathBuf,
    partial: PathBuf,
    /// The deferred samples the writer thread has encoded and written, for reuse.
    spare: Receiver<Box<dyn DeferredSample>>,
    since_flush: usize,
    /// Samples since the last hand-over to the writer thread.
    since_hand_over: usize,
    encoding: LogEncoding,
}

/// The channels' message encoding (docs/mcap-channels.md, "Encodings").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LogEncoding {
    /// Compact JSON, the channels' schemas JSON Schema: readable as text by any JSON tool.
    Json,
    /// Protobuf (`proto/flexvd.proto`): 0.4 of the JSON's bytes before compression (0.77
    /// after), cheaper to write and to compress, lossless for every `f64`. vdyn's
    /// default.
    #[default]
    Protobuf,
}

impl LogEncoding {
    /// The name in messages and on the command line ("json", "protobuf").
    pub fn name(self) -> &'static str {
        match self {
            LogEncoding::Json => "json",
            LogEncoding::Protobuf => "protobuf",
        }
    }
}

impl LogWriter {
    /// Opens and locks `NAME.partial`, registers every channel and writes the metadata
    /// records (name, string map). `library` goes into the MCAP header.
    pub fn create(
        path: &Path,
        library: &str,
        metadata: &[(&str, BTreeMap<String, String>)],
    ) -> Result<Self, LogError> {
        Self::create_with_encoding(path, library, metadata, LogEncoding::Json)
    }

    /// [`LogWriter::create`] with the channels' message encoding `encoding`: every channel
    /// gets it, with its schema in that encoding (the JSON Schema, or the message of
    /// [`super::proto::DESCRIPTOR_SET`]).
    pub fn create_with_encoding(
        path: &Path,
        library: &str,
        metadata: &[(&str, BTreeMap<String, String>)],
        encoding: LogEncoding,
    ) -> Result<Self, LogError> {
        let partial = partial_path(path);
        let io = |action: &str, p: &Path| {
            let action = action.to_owned();
            let p = p.to_owned();
            move |source| LogError::Io {
                path: p,
                action,
                source,
            }
        };
        // Not truncated on open: the file may be another live run's, which the lock protects.
        let lock = OpenOptions::new()
            .create(true)
            .truncate(false)
            .write(true)
            .open(&partial)
            .map_err(io("cannot create", &partial))?;
        match fs4::FileExt::try_lock(&lock) {
            Ok(()) => {}
            Err(fs4::TryLockError::WouldBlock) => {
                return Err(LogError::Locked {
                    path: path.to_owned(),
                    partial,
                });
            }
            Err(fs4::TryLockError::Error(e)) => return Err(io("cannot lock", &partial)(e)),
        }
        lock.set_len(0).map_err(io("cannot write", &partial))?;
        let f = lock.try_clone().map_err(io("cannot write", &partial))?;
        let err = |e| LogError::from_mcap(&partial, "cannot write", e);
        let mut w = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .compression_level(ZSTD_LEVEL)
            // Compression on the writer thread itself, not on zstd worker threads: the
            // run and the writer then use the two cores without oversubscribing them
            // (paper run, process wall 63-65 -> 58-61 ms; the bytes are the same).
            .compression_threads(0)
            .chunk_size(Some(CHUNK_SIZE))
            .profile("")
            .library(library)
            .create(PositionedFile::new(f).map_err(io("cannot write", &partial))?)
            .map_err(err)?;
        let mut channels = [0u16; CHANNELS.len()];
        for (k, ch) in CHANNELS.into_iter().enumerate() {
            let (schema, schema_encoding, message_encoding) = match encoding {
                LogEncoding::Json => (
                    serde_json::to_vec(&ch.schema()).expect("a JSON value serializes"),
                    "jsonschema",
                    "json",
                ),
                LogEncoding::Protobuf => (
                    proto::DESCRIPTOR_SET.to_vec(),
                    proto::SCHEMA_ENCODING,
                    proto::MESSAGE_ENCODING,
                ),
            };
            let sid = w
                .add_schema(ch.schema_name(), schema_encoding, &schema)
                .map_err(err)?;
            channels[k] = w
                .add_channel(sid, ch.topic(), message_encoding, &BTreeMap::new())
                .map_err(err)?;
        }
        for (name, map) in metadata {
            w.write_metadata(&Metadata {
                name: (*name).to_owned(),
                metadata: map.clone(),
            })
            .map_err(err)?;
        }
        // Bounded: at most as many as can be in flight come back; beyond that (a caller
        // that never takes them) the writer thread drops them.
        let (spare_tx, spare) = sync_channel(SPARE_SAMPLES);
        Ok(Self {
            worker: Some(Worker::spawn(w, partial.clone(), channels, spare_tx)?),
            batch: Vec::new(),
            complete: 0,
            lock,
            path: path.to_owned(),
            partial,
            spare,
            since_flush: 0,
            since_hand_over: 0,
            encoding,
        })
    }

    /// The channels' message encoding.
    pub fn encoding(&self) -> LogEncoding {
        self.encoding
    }

    /// The file being written (`NAME.partial`).
    pub fn partial(&self) -> &Path {
        &self.partial
    }

    /// Writes one message on `channel` at simulated time `t` [s], serialized as JSON: for
    /// a log of [`LogEncoding::Json`] only (an encoding error otherwise; a protobuf log
    /// takes its messages encoded, [`LogWriter::put_encoded`]).
    pub fn put(&mut self, channel: Channel, t: f64, msg: &impl Serialize) -> Result<(), LogError> {
        if self.encoding != LogEncoding::Json {
            return Err(LogError::Encode {
                path: self.partial.clone(),
                message: format!(
                    "a {} message given as JSON to a log of {} messages",
                    channel.topic(),
                    self.encoding.name()
                ),
            });
        }
        let data = serde_json::to_vec(msg).map_err(|e| LogError::Encode {
            path: self.partial.clone(),
            message: e.to_string(),
        })?;
        self.put_whole(channel, t, &data)
    }

    /// A message that is complete by itself outside a sample (the road profile, the
    /// status), or one of a sample's.
    fn put_whole(&mut self, channel: Channel, t: f64, data: &[u8]) -> Result<(), LogError> {
        // Outside a sample (the road profile, the status) a message is complete by itself.
        let in_sample = self.batch.len() > self.complete;
        self.put_encoded(channel, t, data)?;
        if !in_sample {
            self.complete = self.batch.len();
        }
        Ok(())
    }

    /// Writes one message already encoded in the log's encoding (`data`: the bytes of one
    /// JSON object or protobuf message of the channel's schema) on `channel` at simulated
    /// time `t` [s]. Outside a sample, [`LogWriter::put_message`] is the one to use.
    pub fn put_encoded(&mut self, channel: Channel, t: f64, data: &[u8]) -> Result<(), LogError> {
        self.batch.push(Job::Message {
            channel,
            ns: time_ns(t),
            data: data.to_vec(),
        });
        Ok(())
    }

    /// Writes one message already encoded in the log's encoding that is complete by
    /// itself, outside the output samples (the road profile).
    pub fn put_message(&mut self, channel: Channel, t: f64, data: &[u8]) -> Result<(), LogError> {
        self.put_whole(channel, t, data)
    }

    /// Hands over one sample's messages to be encoded on the writer thread (in their
    /// place among the messages put before and after). An encoding error comes back like
    /// a write error, at a later hand-over.
    pub fn put_sample(&mut self, sample: Box<dyn DeferredSample>) {
        self.batch.push(Job::Sample(sample));
    }

    /// A sample of type `T` the writer thread has written, back for reuse (its buffers
    /// keep their capacity); `None` if there is none yet.
    pub fn spare_sample<T: DeferredSample>(&mut self) -> Option<Box<T>> {
        let sample: Box<dyn Any> = self.spare.try_recv().ok()?;
        sample.downcast::<T>().ok()
    }

    /// Marks the end of one output sample (all its channels written); every
    /// [`HAND_OVER_EVERY`] samples hands them to the writer thread, and a chunk is flushed
    /// every [`FLUSH_EVERY`] samples. An error of the writer thread (e.g. a full disk)
    /// comes back here, at the next hand-over.
    pub fn end_sample(&mut self) -> Result<(), LogError> {
        self.complete = self.batch.len();
        self.since_flush += 1;
        self.since_hand_over += 1;
        if self.since_flush >= FLUSH_EVERY {
            self.since_flush = 0;
            self.batch.push(Job::Flush);
        } else if self.since_hand_over < HAND_OVER_EVERY {
            return Ok(());
        }
        self.hand_over()
    }

    /// Sends the pending messages to the writer thread; if it has stopped, its error.
    fn hand_over(&mut self) -> Result<(), LogError> {
        self.since_hand_over = 0;
        self.complete = 0;
        let batch = std::mem::take(&mut self.batch);
        let Some(worker) = self.worker.as_ref() else {
            return Err(self.stopped());
        };
        if worker.tx.send(batch).is_ok() {
            return Ok(());
        }
        // The thread returned (only on an error): collect it.
        let worker = self.worker.take().expect("checked above");
        match worker.join(&self.partial) {
            Err(e) => Err(e),
            Ok(_) => Err(self.stopped()),
        }
    }

    fn stopped(&self) -> LogError {
        LogError::Io {
            path: self.partial.clone(),
            action: "cannot write".into(),
            source: std::io::Error::other("the log writer stopped after an earlier error"),
        }
    }

    /// Writes the final status and the summary section, syncs the file, and (for a
    /// completed run only) renames `NAME.partial` to `NAME`. Returns where the log is.
    pub fn finish(mut self, t: f64, status: RunStatus, message: &str) -> Result<PathBuf, LogError> {
        match self.encoding {
            LogEncoding::Json => self.put(
                Channel::Status,
                t,
                &json!({"t": t, "status": status.as_str(), "message": message}),
            )?,
            LogEncoding::Protobuf => {
                let mut data = Vec::new();
                let p = &mut proto::Proto(&mut data);
                p.double(1, t);
                p.string(2, status.as_str());
                p.string(3, message);
                self.put_whole(Channel::Status, t, &data)?;
            }
        }
        self.hand_over()?;
        let worker = self.worker.take().ok_or_else(|| self.stopped())?;
        let mut w = worker.join(&self.partial)?;
        let werr = |e| LogError::from_mcap(&self.partial, "cannot write", e);
        w.finish().map_err(werr)?;
        w.into_inner().into_inner().map_err(|e| LogError::Io {
            path: self.partial.clone(),
            action: "cannot write".into(),
            source: e.into_error(),
        })?;
        self.lock.sync_all().map_err(|source| LogError::Io {
            path: self.partial.clone(),
            action: "cannot write (sync)".into(),
            source,
        })?;
        if status != RunStatus::Completed {
            return Ok(self.partial.clone());
        }
        std::fs::rename(&self.partial, &self.path).map_err(|source| LogError::Io {
            path: self.partial.clone(),
            action: format!("cannot rename to {}", self.path.display()),
            source,
        })?;
        Ok(self.path.clone())
    }
}

impl Drop for LogWriter {
    /// A log dropped without `finish` (a run stopped by a write error): the thread
    /// writes what it was handed and the MCAP writer closes the file as it did in line.
    fn drop(&mut self) {
        // The complete samples not handed over yet; not the part of one that a panic
        // interrupted.
        self.batch.truncate(self.complete);
        if !self.batch.is_empty() {
            let _ = self.hand_over();
        }
        if let Some(w) = self.worker.take() {
            let _ = w.join(&self.partial);
        }
    }
}
