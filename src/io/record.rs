//! The recording: every input line appended to a file that rotates at a
//! size, in the form `pontus replay` reads (each line already carries its
//! TAG block with receive time and input name; the daemon writes it).
//!
//! Rotation renames `pontus.nmea` to `pontus.nmea.1`, `.1` to `.2` and so
//! on, dropping what is older than `keep`. Blocking file I/O: the daemon
//! runs the recorder on a thread of its own, fed by an unbounded channel,
//! so nothing received is lost however slow the planner or the disk.

use crate::config::RecordConfig;
use std::fs::{File, OpenOptions};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// A rotating, appending line log.
#[derive(Debug)]
pub struct Recorder {
    path: PathBuf,
    max_bytes: u64,
    keep: u32,
    out: BufWriter<File>,
    size: u64,
}

fn open_append(path: &Path) -> std::io::Result<(BufWriter<File>, u64)> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)?;
    }
    let f = OpenOptions::new().create(true).append(true).open(path)?;
    let size = f.metadata()?.len();
    Ok((BufWriter::new(f), size))
}

fn numbered(path: &Path, n: u32) -> PathBuf {
    let mut s = path.as_os_str().to_os_string();
    s.push(format!(".{n}"));
    PathBuf::from(s)
}

impl Recorder {
    /// Opens (or creates, with its directory) the recording for appending.
    pub fn open(cfg: &RecordConfig) -> std::io::Result<Recorder> {
        let (out, size) = open_append(&cfg.path)?;
        Ok(Recorder { path: cfg.path.clone(), max_bytes: cfg.max_bytes, keep: cfg.keep, out, size })
    }

    /// Appends one line (its terminator is added here), rotating first if
    /// the line would take the file past its size.
    pub fn append(&mut self, line: &str) -> std::io::Result<()> {
        let n = line.len() as u64 + 2;
        if self.size > 0 && self.size + n > self.max_bytes {
            self.rotate()?;
        }
        self.out.write_all(line.as_bytes())?;
        self.out.write_all(b"\r\n")?;
        self.size += n;
        Ok(())
    }

    /// Writes what is buffered to the file.
    pub fn flush(&mut self) -> std::io::Result<()> {
        self.out.flush()
    }

    fn rotate(&mut self) -> std::io::Result<()> {
        self.out.flush()?;
        if self.keep == 0 {
            std::fs::remove_file(&self.path)?;
        } else {
            // Oldest first, so no rename overwrites a file still to be moved.
            let _ = std::fs::remove_file(numbered(&self.path, self.keep));
            for n in (1..self.keep).rev() {
                let from = numbered(&self.path, n);
                if from.exists() {
                    std::fs::rename(&from, numbered(&self.path, n + 1))?;
                }
            }
            std::fs::rename(&self.path, numbered(&self.path, 1))?;
        }
        let (out, size) = open_append(&self.path)?;
        self.out = out;
        self.size = size;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn appends_rotates_and_keeps() {
        let dir = std::env::temp_dir().join(format!("pontus-record-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let path = dir.join("sub/rec.nmea");
        let cfg = RecordConfig { path: path.clone(), max_bytes: 50, keep: 2 };
        let mut r = Recorder::open(&cfg).unwrap();
        // 20 + 2 bytes a line: two lines a file.
        for i in 0..7 {
            r.append(&format!("{i:020}")).unwrap();
        }
        r.flush().unwrap();
        let read = |p: &Path| std::fs::read_to_string(p).unwrap();
        assert_eq!(read(&path), format!("{:020}\r\n", 6));
        assert_eq!(read(&numbered(&path, 1)), format!("{:020}\r\n{:020}\r\n", 4, 5));
        assert_eq!(read(&numbered(&path, 2)), format!("{:020}\r\n{:020}\r\n", 2, 3));
        assert!(!numbered(&path, 3).exists());
        drop(r);
        // Reopening appends.
        let mut r = Recorder::open(&cfg).unwrap();
        r.append("x").unwrap();
        r.flush().unwrap();
        assert_eq!(read(&path), format!("{:020}\r\nx\r\n", 6));
        let _ = std::fs::remove_dir_all(&dir);
    }
}
