//! The file an MCAP writer writes into, behind a buffer, with its write position kept in
//! memory.
//!
//! `mcap::Writer` asks its sink for the position before and after every chunk and index
//! record (`stream_position`). `BufWriter<File>` answers that by flushing its buffer and
//! asking the kernel (an `lseek` and an extra `write` each time: ~360 `lseek`s and ~260
//! `write`s in the paper run's log). Here the answer is the count of bytes written since
//! the start; only a real move (the writer goes back to a chunk's header and returns to
//! the end) reaches the file. The bytes written are the same.

use std::fs::File;
use std::io::{self, BufWriter, IntoInnerError, Seek, SeekFrom, Write};

/// A buffered file that knows its position (see the module docs).
#[derive(Debug)]
pub struct PositionedFile {
    buf: BufWriter<File>,
    pos: u64,
}

impl PositionedFile {
    /// Buffers `file`, starting at its current position (one `lseek`).
    pub fn new(mut file: File) -> io::Result<Self> {
        let pos = file.stream_position()?;
        Ok(Self {
            buf: BufWriter::new(file),
            pos,
        })
    }

    /// Flushes the buffer and gives the file back.
    pub fn into_inner(self) -> Result<File, IntoInnerError<BufWriter<File>>> {
        self.buf.into_inner()
    }
}

impl Write for PositionedFile {
    fn write(&mut self, bytes: &[u8]) -> io::Result<usize> {
        let n = self.buf.write(bytes)?;
        self.pos += n as u64;
        Ok(n)
    }

    fn write_all(&mut self, bytes: &[u8]) -> io::Result<()> {
        // All or an error: after an error the position is asked of the file again.
        match self.buf.write_all(bytes) {
            Ok(()) => {
                self.pos += bytes.len() as u64;
                Ok(())
            }
            Err(e) => {
                if let Ok(p) = self.buf.stream_position() {
                    self.pos = p;
                }
                Err(e)
            }
        }
    }

    fn flush(&mut self) -> io::Result<()> {
        self.buf.flush()
    }
}

impl Seek for PositionedFile {
    fn seek(&mut self, to: SeekFrom) -> io::Result<u64> {
        if to == SeekFrom::Current(0) {
            return Ok(self.pos);
        }
        // BufWriter flushes before it moves.
        self.pos = self.buf.seek(to)?;
        Ok(self.pos)
    }

    fn stream_position(&mut self) -> io::Result<u64> {
        Ok(self.pos)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Read;

    /// The kept position follows every write and move as the file's own would, and the
    /// bytes come out as written (an overwrite in the middle included, as the MCAP writer
    /// does with a chunk's header).
    #[test]
    fn position_and_bytes_match_the_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("f");
        let mut f = PositionedFile::new(File::create(&path).unwrap()).unwrap();
        let mut expected = Vec::new();
        for k in 0..2000u32 {
            let chunk = vec![(k % 251) as u8; (k % 37) as usize];
            f.write_all(&chunk).unwrap();
            expected.extend_from_slice(&chunk);
            assert_eq!(f.stream_position().unwrap(), expected.len() as u64);
            if k % 500 == 499 {
                // Back to overwrite 4 bytes at 10, then to the end.
                assert_eq!(f.seek(SeekFrom::Start(10)).unwrap(), 10);
                f.write_all(b"head").unwrap();
                expected[10..14].copy_from_slice(b"head");
                assert_eq!(f.stream_position().unwrap(), 14);
                assert_eq!(f.seek(SeekFrom::End(0)).unwrap(), expected.len() as u64);
            }
        }
        let mut file = f.into_inner().unwrap();
        // The file's own position agrees with the kept one.
        assert_eq!(file.stream_position().unwrap(), expected.len() as u64);
        drop(file);
        let mut got = Vec::new();
        File::open(&path).unwrap().read_to_end(&mut got).unwrap();
        assert_eq!(got, expected);
    }

    /// A file opened for appending with bytes in it starts at its real position.
    #[test]
    fn starts_where_the_file_is() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("f");
        std::fs::write(&path, b"0123456789").unwrap();
        let mut file = std::fs::OpenOptions::new().write(true).open(&path).unwrap();
        file.seek(SeekFrom::Start(7)).unwrap();
        let mut f = PositionedFile::new(file).unwrap();
        assert_eq!(f.stream_position().unwrap(), 7);
        f.write_all(b"ab").unwrap();
        assert_eq!(f.stream_position().unwrap(), 9);
        drop(f);
        assert_eq!(std::fs::read(&path).unwrap(), b"0123456ab9");
    }
}
