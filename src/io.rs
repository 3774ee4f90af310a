//! Files. CSV (the csv crate, [`csv_records`] / [`CsvText`]): command schedules and action
//! sequences in, trajectories out; malformed input is an error that names the file and line.
//! Every output is written through a temporary and a rename ([`Output`], [`write_via_temp`]).

use crate::error::Error;
use crate::sim::Sample;
use std::io::Write;

/// Reads a command file: header `u1,...,uK` (K = `count`), then one row per control step with
/// values in {-1, 0, 1}. Blank lines and lines starting with `#` are skipped.
pub fn read_commands(path: &str, count: usize) -> Result<Vec<Vec<i8>>, Error> {
    parse_commands(&read_text(path)?, path, count)
}

/// As [`read_commands`], from text.
pub fn parse_commands(text: &str, path: &str, count: usize) -> Result<Vec<Vec<i8>>, Error> {
    parse_table(text, path, "u", count, |v: i8| (-1..=1).contains(&v), "-1, 0 or 1", "command")
}

/// Reads a whole file as text; the error names the file.
pub fn read_text(path: &str) -> Result<String, Error> {
    std::fs::read_to_string(path).map_err(|e| Error::Io { path: path.into(), message: e.to_string() })
}

/// The records of a CSV text, read by the csv crate: a UTF-8 byte-order mark dropped (spreadsheet
/// exports write one), quoted fields and CRLF line ends handled, fields trimmed, blank lines and
/// lines starting with `#` skipped. Each record comes with its 1-based line, for errors that name
/// `path:line`. The first record is the header.
pub fn csv_records(text: &str, path: &str) -> Result<Vec<(usize, Vec<String>)>, Error> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .trim(csv::Trim::All)
        .comment(Some(b'#'))
        .from_reader(text.as_bytes());
    let mut out = Vec::new();
    let mut lines = RecordLines::new(text);
    for record in reader.records() {
        let mut line_at = |p: Option<&csv::Position>| p.map_or(0, |p| lines.line_of(p.byte() as usize));
        let record = record.map_err(|e| Error::Parse { path: path.into(), line: line_at(e.position()), message: e.to_string() })?;
        let line = line_at(record.position());
        let fields: Vec<String> = record.iter().map(str::to_string).collect();
        // A line of blanks, or a comment after leading blanks.
        if fields.iter().all(String::is_empty) || fields[0].starts_with('#') {
            continue;
        }
        out.push((line, fields));
    }
    Ok(out)
}

/// The 1-based lines records start on, for a text read front to back. The csv crate's position
/// is where its reader began looking (the previous terminator's last byte, before comment and
/// blank lines), and its line count leaves those lines out: count newlines up to the byte (from
/// where the previous record was counted, so a file is scanned once), then step over what the
/// reader skipped.
struct RecordLines<'a> {
    text: &'a str,
    /// Newlines before `byte` are counted in `line`.
    byte: usize,
    line: usize,
}

impl<'a> RecordLines<'a> {
    fn new(text: &'a str) -> Self {
        Self { text, byte: 0, line: 1 }
    }

    fn line_of(&mut self, byte: usize) -> usize {
        let byte = byte.min(self.text.len());
        if byte >= self.byte {
            self.line += self.text.as_bytes()[self.byte..byte].iter().filter(|&&b| b == b'\n').count();
            self.byte = byte;
        }
        let mut line = self.line;
        let mut rest = self.text.get(self.byte..).unwrap_or("");
        loop {
            if let Some(r) = rest.strip_prefix('\n') {
                line += 1;
                rest = r;
                continue;
            }
            match rest.find('\n') {
                Some(end) if rest[..end].trim().is_empty() || rest[..end].trim_start().starts_with('#') => {
                    line += 1;
                    rest = &rest[end + 1..];
                }
                _ => return line,
            }
        }
    }
}

/// A CSV text built record by record by the csv crate (fields quoted where they must be,
/// `\n` line ends).
pub struct CsvText(csv::Writer<Vec<u8>>);

impl CsvText {
    /// A text starting with the `header` record.
    pub fn new<S: AsRef<str>>(header: &[S]) -> Self {
        let mut w = Self(csv::WriterBuilder::new().from_writer(Vec::new()));
        w.row(header.iter().map(|h| h.as_ref().to_string()));
        w
    }

    /// Appends one record.
    pub fn row(&mut self, fields: impl IntoIterator<Item = String>) {
        self.0.write_record(fields.into_iter()).expect("writing into memory cannot fail");
    }

    /// The text.
    pub fn finish(self) -> String {
        let bytes = self.0.into_inner().expect("writing into memory cannot fail");
        String::from_utf8(bytes).expect("the records are UTF-8 strings")
    }
}

/// A table of small integers: header `{prefix}1,...,{prefix}K`, then rows of K values each
/// passing `allowed` (described by `allowed_text` in errors). Blank lines and lines starting with
/// `#` are skipped; errors name the file and the 1-based line. Commands and actions use it.
pub fn parse_table<T: std::str::FromStr + Copy>(
    text: &str,
    path: &str,
    prefix: &str,
    count: usize,
    allowed: impl Fn(T) -> bool,
    allowed_text: &str,
    what: &str,
) -> Result<Vec<Vec<T>>, Error> {
    let err = |line: usize, message: String| Error::Parse { path: path.into(), line, message };
    let mut records = csv_records(text, path)?.into_iter();
    let expected: Vec<String> = (1..=count).map(|i| format!("{prefix}{i}")).collect();
    let (hl, header) = records.next().ok_or_else(|| err(1, format!("empty file: expected the header {}", expected.join(","))))?;
    if header != expected {
        return Err(err(hl, format!("header `{}`: expected `{}`", header.join(","), expected.join(","))));
    }
    let mut rows = Vec::new();
    for (line, fields) in records {
        if fields.len() != count {
            return Err(err(line, format!("{} values: expected {count}", fields.len())));
        }
        let mut row = Vec::with_capacity(count);
        for (c, f) in fields.iter().enumerate() {
            match f.parse::<T>() {
                Ok(v) if allowed(v) => row.push(v),
                _ => return Err(err(line, format!("{prefix}{} = `{f}`: allowed {allowed_text}", c + 1))),
            }
        }
        rows.push(row);
    }
    if rows.is_empty() {
        return Err(err(hl, format!("no {what} rows after the header")));
    }
    Ok(rows)
}

/// Writes samples as `step,t,x,y,z,F1..FK` with full precision (17 significant digits).
pub fn write_trajectory(path: &str, samples: &[Sample], count: usize) -> Result<(), Error> {
    let mut out = Output::create(path, &[])?;
    write_trajectory_to(&mut out, samples, count)?;
    out.commit()
}

/// [`write_trajectory`] into an open [`Output`] (not committed).
pub fn write_trajectory_to(out: &mut Output, samples: &[Sample], count: usize) -> Result<(), Error> {
    let forces: Vec<String> = (1..=count).map(|i| format!("F{i}")).collect();
    let r = (|| {
        let w = out.writer();
        writeln!(w, "step,t,x,y,z,{}", forces.join(","))?;
        for s in samples {
            write!(w, "{},{:.17e},{:.17e},{:.17e},{:.17e}", s.step, s.time, s.tip_position[0], s.tip_position[1], s.tip_position[2])?;
            for f in &s.forces[..count] {
                write!(w, ",{f:.17e}")?;
            }
            writeln!(w)?;
        }
        Ok(())
    })();
    r.map_err(|e: std::io::Error| out.error(e))
}

/// A trajectory CSV with a `step,t,x,y,z,...` header, as columns of numbers.
#[derive(Clone, Debug)]
pub struct Trajectory {
    pub columns: Vec<String>,
    pub rows: Vec<Vec<f64>>,
}

impl Trajectory {
    /// Reads any numeric CSV with a header line ([`csv_records`]).
    pub fn read(path: &str) -> Result<Self, Error> {
        let text = read_text(path)?;
        let mut records = csv_records(&text, path)?.into_iter();
        let (_, columns) = records.next().ok_or_else(|| Error::Parse { path: path.into(), line: 1, message: "empty file".into() })?;
        let mut rows = Vec::new();
        for (line, fields) in records {
            let row: Result<Vec<f64>, _> = fields.iter().map(|f| f.parse::<f64>()).collect();
            let row = row.map_err(|e| Error::Parse { path: path.into(), line, message: e.to_string() })?;
            if row.len() != columns.len() {
                return Err(Error::Parse { path: path.into(), line, message: format!("{} values, header has {}", row.len(), columns.len()) });
            }
            rows.push(row);
        }
        Ok(Self { columns, rows })
    }

    /// Index of a column by name.
    pub fn column(&self, name: &str) -> Option<usize> {
        self.columns.iter().position(|c| c == name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The csv crate's reading: CRLF line ends, a quoted field, a BOM, comment and blank lines,
    /// and the line an error names counts every physical line.
    #[test]
    fn crlf_quotes_and_comments_are_read_and_lines_counted() {
        let rows = parse_commands("\u{feff}u1,u2,u3,u4\r\n1,0,\"-1\",0\r\n  # note\r\n\r\n0, 0 ,0,1\r\n", "c.csv", 4).unwrap();
        assert_eq!(rows, vec![vec![1, 0, -1, 0], vec![0, 0, 0, 1]]);
        match parse_commands("u1,u2,u3,u4\r\n# note\r\n\r\n1,0,0\r\n", "c.csv", 4) {
            Err(Error::Parse { line, message, .. }) => assert_eq!((line, message.as_str()), (4, "3 values: expected 4")),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn commands_parse_and_reject_bad_rows() {
        let ok = parse_commands("u1,u2,u3,u4\n0,0,1,0\n\n# c\n-1,0,0,1\n", "c.csv", 4).unwrap();
        assert_eq!(ok, vec![vec![0, 0, 1, 0], vec![-1, 0, 0, 1]]);
        let bad = [
            ("", "empty"),
            ("a,b\n0,0", "header"),
            ("u1,u2,u3,u4\n0,0,2,0", "u3 = `2`"),
            ("u1,u2,u3,u4\n0,0,0", "3 values"),
            ("u1,u2,u3,u4\n0,x,0,0", "u2 = `x`"),
            ("u1,u2,u3,u4\n", "no command rows"),
        ];
        for (text, msg) in bad {
            let e = parse_commands(text, "c.csv", 4).unwrap_err().to_string();
            assert!(e.contains(msg) && e.starts_with("c.csv:"), "{text:?}: {e}");
        }
    }
}

/// An output file that appears only when complete: written to a temporary file beside the target
/// and renamed over it by [`Output::commit`], so a run that fails leaves whatever was there. A
/// target that exists and is not a regular file (a FIFO, `/dev/stdout`) is written directly and
/// opened once. An output that is one of the run's inputs is refused before anything is written.
pub struct Output {
    path: std::path::PathBuf,
    /// The temporary file while uncommitted (None when writing directly).
    tmp: Option<std::path::PathBuf>,
    writer: std::io::BufWriter<std::fs::File>,
}

/// Refuses `path` as an output when it is one of `inputs`: the same file (device and inode, so
/// `./c.ckpt`, an absolute path and a symlink are all caught), not the same name.
pub fn check_not_input(path: impl AsRef<std::path::Path>, inputs: &[&str]) -> Result<(), Error> {
    let path = path.as_ref();
    if let Ok(m) = std::fs::metadata(path) {
        for input in inputs {
            if std::fs::metadata(input).is_ok_and(|i| same_file(&m, &i)) {
                return Err(Error::Io { path: path.display().to_string(), message: format!("is also the input `{input}`: refusing to overwrite an input; choose another output path") });
            }
        }
    }
    Ok(())
}

/// The temporary file beside `target` that becomes it: `.NAME.tmp-PID.EXT` (the extension kept,
/// for writers that choose the format by it).
fn temp_beside(target: &std::path::Path) -> Result<std::path::PathBuf, Error> {
    let stem = target.file_stem().ok_or_else(|| Error::Io { path: target.display().to_string(), message: "not a file path".into() })?;
    let ext = target.extension().map_or(String::new(), |e| format!(".{}", e.to_string_lossy()));
    let prefix = format!(".{}.tmp-", stem.to_string_lossy());
    remove_stale_temps(target, &prefix, &ext);
    Ok(target.with_file_name(format!("{prefix}{}{ext}", std::process::id())))
}

/// Removes the temporaries of `target` that a killed process left (`PREFIX<pid>EXT` whose process
/// no longer runs and that nobody wrote for [`STALE_AFTER`]: SIGKILL and power loss skip every
/// clean-up path). A directory is looked at once per process (a run writing thousands of
/// checkpoints into one does not rescan it each time). Linux only (the process table is read from
/// /proc; a writer in another PID namespace looks dead, hence the age as well); elsewhere nothing
/// is removed.
fn remove_stale_temps(target: &std::path::Path, prefix: &str, ext: &str) {
    static SEEN: std::sync::Mutex<Vec<(std::path::PathBuf, String)>> = std::sync::Mutex::new(Vec::new());
    if !std::path::Path::new("/proc/self").exists() {
        return;
    }
    let dir = target.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(std::path::Path::new("."));
    {
        let mut seen = SEEN.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        let key = (dir.to_path_buf(), format!("{prefix}*{ext}"));
        if seen.contains(&key) {
            return;
        }
        seen.push(key);
    }
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    for entry in entries.flatten() {
        let name = entry.file_name();
        let pid = name.to_str().and_then(|n| n.strip_prefix(prefix)).and_then(|r| r.strip_suffix(ext)).and_then(|p| p.parse::<u32>().ok());
        let Some(pid) = pid.filter(|&p| p != std::process::id()) else { continue };
        let old = entry.metadata().ok().filter(|m| m.is_file()).and_then(|m| m.modified().ok()).and_then(|t| t.elapsed().ok()).is_some_and(|age| age >= STALE_AFTER);
        if old && !std::path::Path::new(&format!("/proc/{pid}")).exists() {
            let _ = std::fs::remove_file(entry.path());
        }
    }
}

/// A dead process's temporary is removed once it has not been written for this long.
const STALE_AFTER: std::time::Duration = std::time::Duration::from_secs(600);

/// Writes the file `path` through `write`, which is given a temporary path beside it, then
/// renames that over `path`: a failed or interrupted write leaves whatever was there, and the
/// temporary is removed on every error. `inputs` are refused as the output ([`check_not_input`]).
/// For writers that want a path (image encoders); [`Output`] is the same rule for a stream.
pub fn write_via_temp<T, E: From<Error>>(path: impl AsRef<std::path::Path>, inputs: &[&str], write: impl FnOnce(&std::path::Path) -> Result<T, E>) -> Result<T, E> {
    let target = path.as_ref().to_path_buf();
    check_not_input(&target, inputs)?;
    let tmp = temp_beside(&target)?;
    let result = write(&tmp).and_then(|v| {
        std::fs::rename(&tmp, &target).map_err(|e| Error::Io { path: target.display().to_string(), message: e.to_string() })?;
        Ok(v)
    });
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// Writes `bytes` to the file `path` through a temporary beside it ([`write_via_temp`]).
pub fn write_bytes_via_temp(path: impl AsRef<std::path::Path>, bytes: &[u8]) -> Result<(), Error> {
    let path = path.as_ref();
    write_via_temp(path, &[], |tmp| std::fs::write(tmp, bytes).map_err(|e| Error::Io { path: path.display().to_string(), message: e.to_string() }))
}

impl Write for Output {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.writer.write(buf)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.writer.flush()
    }
}

impl Output {
    /// Opens `path` for writing; `inputs` are the files the run reads (refused as the output).
    pub fn create(path: &str, inputs: &[&str]) -> Result<Self, Error> {
        let io = |p: &std::path::Path, e: std::io::Error| Error::Io { path: p.display().to_string(), message: e.to_string() };
        let target = std::path::PathBuf::from(path);
        check_not_input(path, inputs)?;
        let existing = std::fs::metadata(&target).ok();
        if existing.as_ref().is_some_and(|m| !m.is_file()) {
            let f = std::fs::OpenOptions::new().write(true).open(&target).map_err(|e| io(&target, e))?;
            return Ok(Self { path: target, tmp: None, writer: std::io::BufWriter::new(f) });
        }
        let tmp = temp_beside(&target)?;
        let f = std::fs::File::create(&tmp).map_err(|e| io(&target, e))?;
        Ok(Self { path: target, tmp: Some(tmp), writer: std::io::BufWriter::new(f) })
    }

    /// The buffered writer (for `write!`).
    pub fn writer(&mut self) -> &mut impl Write {
        &mut self.writer
    }

    /// An I/O error on this output, as the crate's error.
    pub fn error(&self, e: std::io::Error) -> Error {
        Error::Io { path: self.path.display().to_string(), message: e.to_string() }
    }

    /// Flushes and moves the file into place.
    pub fn commit(mut self) -> Result<(), Error> {
        self.writer.flush().map_err(|e| self.error(e))?;
        if let Some(tmp) = self.tmp.take() {
            std::fs::rename(&tmp, &self.path).map_err(|e| {
                let _ = std::fs::remove_file(&tmp);
                self.error(e)
            })?;
        }
        Ok(())
    }
}

impl Drop for Output {
    /// An uncommitted output leaves no temporary file behind.
    fn drop(&mut self) {
        if let Some(tmp) = self.tmp.take() {
            let _ = std::fs::remove_file(tmp);
        }
    }
}

/// The same file (device and inode on Unix; elsewhere never, the check is then skipped).
fn same_file(a: &std::fs::Metadata, b: &std::fs::Metadata) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        a.dev() == b.dev() && a.ino() == b.ino()
    }
    #[cfg(not(unix))]
    {
        let _ = (a, b);
        false
    }
}

/// A run directory held by one process: `DIR/.lock` holds its process id, created atomically
/// (`create_new`), removed when the lock is dropped. A second holder is refused, naming the
/// process; a lock whose process is gone (Linux: no `/proc/PID`) is taken over.
#[derive(Debug)]
pub struct DirLock {
    path: std::path::PathBuf,
}

impl DirLock {
    /// The lock file's name inside the directory.
    pub const FILE: &'static str = ".lock";

    /// Locks `dir` (which must exist).
    pub fn acquire(dir: &std::path::Path) -> Result<Self, Error> {
        let path = dir.join(Self::FILE);
        let io = |e: std::io::Error| Error::Io { path: path.display().to_string(), message: e.to_string() };
        for _ in 0..2 {
            match std::fs::OpenOptions::new().write(true).create_new(true).open(&path) {
                Ok(mut f) => {
                    write!(f, "{}", std::process::id()).map_err(io)?;
                    return Ok(Self { path });
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                    let holder = std::fs::read_to_string(&path).unwrap_or_default();
                    let pid: Option<u32> = holder.trim().parse().ok();
                    let gone = std::path::Path::new("/proc/self").exists() && pid.is_some_and(|p| !std::path::Path::new(&format!("/proc/{p}")).exists());
                    if !gone {
                        return Err(Error::Io {
                            path: dir.display().to_string(),
                            message: format!(
                                "is in use by process {} (another `softrod train` on this directory?); wait for it, choose another directory, or remove {} if no such run is going",
                                holder.trim(),
                                path.display()
                            ),
                        });
                    }
                    // Left by a process that is gone (killed): take it over.
                    let _ = std::fs::remove_file(&path);
                }
                Err(e) => return Err(io(e)),
            }
        }
        Err(Error::Io { path: path.display().to_string(), message: "could not be created (another process took it over)".into() })
    }
}

impl Drop for DirLock {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.path);
    }
}

#[cfg(test)]
mod lock_tests {
    use super::DirLock;

    /// One holder at a time; released on drop; a stale lock (a process id that does not run) is
    /// taken over where /proc tells.
    #[test]
    fn a_directory_has_one_holder() {
        let dir = std::env::temp_dir().join(format!("softrod-lock-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let a = DirLock::acquire(&dir).unwrap();
        let e = DirLock::acquire(&dir).unwrap_err().to_string();
        assert!(e.contains("is in use by process") && e.contains(&std::process::id().to_string()), "{e}");
        drop(a);
        assert!(!dir.join(DirLock::FILE).exists());
        let b = DirLock::acquire(&dir).unwrap();
        drop(b);
        if std::path::Path::new("/proc/self").exists() {
            std::fs::write(dir.join(DirLock::FILE), "4294967294").unwrap();
            let c = DirLock::acquire(&dir).unwrap();
            drop(c);
        }
        std::fs::remove_dir_all(&dir).ok();
    }
}

// Gzip (the report's compressed tables and checkpoints: `.gz` files, RFC 1952, written with no
// name and time stamp so the same bytes give the same file).

/// The most bytes [`gunzip`] gives (a damaged or hostile file does not fill the memory).
pub const MAX_GUNZIP_BYTES: u64 = 1 << 30;

/// True when `bytes` start with gzip's magic number.
pub fn is_gzip(bytes: &[u8]) -> bool {
    bytes.starts_with(&[0x1f, 0x8b])
}

/// `bytes` gzip-compressed at the highest level (deterministic: no name, time stamp 0).
pub fn gzip(bytes: &[u8]) -> Vec<u8> {
    use flate2::{write::GzEncoder, Compression};
    let mut enc = GzEncoder::new(Vec::with_capacity(bytes.len() / 2), Compression::best());
    enc.write_all(bytes).expect("writing to memory");
    enc.finish().expect("writing to memory")
}

/// The content of gzip data (every member), at most [`MAX_GUNZIP_BYTES`].
pub fn gunzip(bytes: &[u8]) -> std::io::Result<Vec<u8>> {
    use std::io::Read;
    let mut out = Vec::new();
    flate2::read::MultiGzDecoder::new(bytes).take(MAX_GUNZIP_BYTES + 1).read_to_end(&mut out)?;
    if out.len() as u64 > MAX_GUNZIP_BYTES {
        return Err(std::io::Error::other(format!("more than {MAX_GUNZIP_BYTES} bytes uncompressed")));
    }
    Ok(out)
}

/// A file's bytes, decompressed when it is gzip (told by its first bytes, not its name).
pub fn read_maybe_gz(path: impl AsRef<std::path::Path>) -> Result<Vec<u8>, Error> {
    let path = path.as_ref();
    let io = |e: std::io::Error| Error::Io { path: path.display().to_string(), message: e.to_string() };
    let bytes = std::fs::read(path).map_err(io)?;
    if is_gzip(&bytes) {
        gunzip(&bytes).map_err(|e| Error::Io { path: path.display().to_string(), message: format!("gzip: {e}") })
    } else {
        Ok(bytes)
    }
}

/// The text of `path`, or of `path.gz` when only that exists (a table the report keeps
/// compressed: `learning_curve.csv` is read from `learning_curve.csv.gz`).
pub fn read_text_or_gz(path: impl AsRef<std::path::Path>) -> Result<String, Error> {
    let path = path.as_ref();
    let gz = std::path::PathBuf::from(format!("{}.gz", path.display()));
    let chosen = if !path.exists() && gz.exists() { gz } else { path.to_path_buf() };
    let bytes = read_maybe_gz(&chosen)?;
    String::from_utf8(bytes).map_err(|_| Error::Io { path: chosen.display().to_string(), message: "not UTF-8 text".into() })
}

/// Replaces the file `path` by `path.gz` (its gzip, [`gzip`]), written through a temporary;
/// returns the new path.
pub fn gzip_file(path: impl AsRef<std::path::Path>) -> Result<std::path::PathBuf, Error> {
    let path = path.as_ref();
    let bytes = std::fs::read(path).map_err(|e| Error::Io { path: path.display().to_string(), message: e.to_string() })?;
    let gz = std::path::PathBuf::from(format!("{}.gz", path.display()));
    write_bytes_via_temp(&gz, &gzip(&bytes))?;
    std::fs::remove_file(path).map_err(|e| Error::Io { path: path.display().to_string(), message: e.to_string() })?;
    Ok(gz)
}

#[cfg(test)]
mod gzip_tests {
    use super::*;

    /// Round trip; the same bytes give the same file; a name ending in .gz is found; gzip is
    /// told by content.
    #[test]
    fn gzip_round_trips_and_is_read_in_place_of_the_plain_file() {
        let text = "episode,return\n".to_string() + &(1..2000).map(|i| format!("{i},{}\n", -1.0 / i as f64)).collect::<String>();
        let z = gzip(text.as_bytes());
        assert!(is_gzip(&z) && z.len() < text.len() / 2);
        assert_eq!(z, gzip(text.as_bytes()));
        assert_eq!(gunzip(&z).unwrap(), text.as_bytes());
        assert!(gunzip(&z[..z.len() - 9]).is_err(), "a truncated file is an error");
        let dir = std::env::temp_dir().join(format!("softrod-gzip-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let plain = dir.join("curve.csv");
        std::fs::write(&plain, &text).unwrap();
        assert_eq!(read_text_or_gz(&plain).unwrap(), text);
        let gz = gzip_file(&plain).unwrap();
        assert!(!plain.exists() && gz.ends_with("curve.csv.gz"));
        assert_eq!(read_text_or_gz(&plain).unwrap(), text, "the .gz is read for the plain name");
        assert_eq!(read_maybe_gz(&gz).unwrap(), text.as_bytes());
        let e = read_text_or_gz(dir.join("missing.csv")).unwrap_err().to_string();
        assert!(e.contains("missing.csv"), "{e}");
        std::fs::remove_dir_all(&dir).ok();
    }
}
