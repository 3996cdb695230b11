//! Files of `blade_sim`: the time-series CSV of `run` (written, and read back into an
//! [`analysis::Record`](crate::analysis::Record) for `analyze`), and the small CSV tables and
//! text files of the analyses, and the bounded read of a parameters file (`read_parameters`,
//! for both binaries). A shell, not physics: it owns the files and writes each to a
//! `.part` file that is renamed on success, so an interrupted or failed run leaves no truncated
//! file behind.

use crate::analysis::Record;
use crate::integrator::Sample;
use crate::integrator::{DiscSample, DiscSimulation};
use crate::model::ContactKind;
use crate::session::{
    BLADE_COLUMNS, Column, ColumnValue, SECTOR_COLUMNS, SectorRow, Sink, SinkError, System,
};
use std::fs::File;
use std::io::{self, BufWriter};
use std::path::{Path, PathBuf};

/// The CSV header of a system's columns (`time_s`, `y1_m`, ...; docs/analysis.md).
pub fn csv_header<S>(columns: &[Column<S>]) -> Vec<String> {
    columns.iter().map(Column::header).collect()
}

/// Writes a system's samples as CSV rows (its [`Column`]s) to `<path>.part`, renamed to `path`
/// when the sink is finished ([`Sink::finish`]); dropped unfinished, it removes the `.part`
/// file; abandoned, also the file it committed.
pub struct CsvWriter<S: 'static = Sample> {
    columns: &'static [Column<S>],
    writer: Option<csv::Writer<BufWriter<File>>>,
    /// Whether `commit` renamed the file into place (an abandon then removes it).
    committed: bool,
    part: PathBuf,
    path: PathBuf,
    scratch: String,
}

impl CsvWriter {
    /// `timeseries.csv` of the paper's blade: creates the file and writes the header row.
    pub fn create(path: &Path) -> io::Result<Self> {
        Self::with_columns(path, BLADE_COLUMNS)
    }
}

impl<S> CsvWriter<S> {
    /// Creates the file and writes the header row of `columns`.
    /// A header that cannot be written (a full disk) leaves no `.part` file.
    pub fn with_columns(path: &Path, columns: &'static [Column<S>]) -> io::Result<Self> {
        Self::buffered(path, columns, 1 << 20)
    }

    /// [`CsvWriter::with_columns`] with a write buffer of `capacity` bytes (a disc writes a
    /// file per blade, each with a smaller buffer).
    pub fn buffered(
        path: &Path,
        columns: &'static [Column<S>],
        capacity: usize,
    ) -> io::Result<Self> {
        let part = part_path(path);
        let file = File::create(&part)?;
        let mut writer = csv::Writer::from_writer(BufWriter::with_capacity(capacity, file));
        if let Err(e) = writer.write_record(csv_header(columns)) {
            drop(writer);
            let _ = std::fs::remove_file(&part);
            return Err(e.into());
        }
        Ok(Self {
            columns,
            writer: Some(writer),
            committed: false,
            part,
            path: path.to_path_buf(),
            scratch: String::with_capacity(32),
        })
    }

    /// Appends one sample.
    pub fn write(&mut self, s: &S) -> io::Result<()> {
        use std::fmt::Write;
        let Some(writer) = self.writer.as_mut() else {
            return Err(io::Error::other("written to after it was finished"));
        };
        for c in self.columns {
            match &c.value {
                ColumnValue::Number(of) => {
                    self.scratch.clear();
                    // Shortest representation that reads back to the same f64.
                    let _ = write!(self.scratch, "{:e}", of(s));
                    writer.write_field(&self.scratch)?;
                }
                ColumnValue::Label { of, names } => writer.write_field(names[of(s)])?,
            }
        }
        writer.write_record(None::<&[u8]>)?;
        Ok(())
    }

    /// Flushes and renames the file into place; on failure (a full disk) the partial file is
    /// removed.
    fn commit(&mut self) -> io::Result<()> {
        let Some(writer) = self.writer.take() else {
            return Ok(());
        };
        let flushed = writer
            .into_inner()
            .map_err(|e| e.into_error())
            .and_then(|mut w| {
                use std::io::Write;
                w.flush()
            })
            .and_then(|()| std::fs::rename(&self.part, &self.path));
        match &flushed {
            Ok(()) => self.committed = true,
            Err(_) => {
                let _ = std::fs::remove_file(&self.part);
            }
        }
        flushed
    }

    /// Removes the partial file, or the file this writer committed.
    fn discard(&mut self) {
        self.remove_part();
        if std::mem::take(&mut self.committed) {
            let _ = std::fs::remove_file(&self.path);
        }
    }

    /// Drops the partial file, if it is still being written.
    fn remove_part(&mut self) {
        if self.writer.take().is_some() {
            let _ = std::fs::remove_file(&self.part);
        }
    }
}

/// Unfinished: the partial file is removed (a committed file stays).
impl<S> Drop for CsvWriter<S> {
    fn drop(&mut self) {
        self.remove_part();
    }
}

/// A time-series CSV: every sample it is given (thin it with `session::Every`); an error names
/// the file it becomes.
impl<Y: System> Sink<Y> for CsvWriter<Y::Sample> {
    fn sample(&mut self, _step: u64, s: &Y::Sample) -> Result<(), SinkError> {
        self.write(s).map_err(|e| SinkError::file(&self.path, e))
    }
    fn finish(&mut self) -> Result<(), SinkError> {
        self.commit().map_err(|e| SinkError::file(&self.path, e))
    }
    /// The partial file, or the file this run committed (a later sink of the run failed to
    /// commit): nothing of the run is left.
    fn abandon(&mut self) {
        self.discard();
    }
}

/// Why `timeseries.csv` could not be read back.
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    /// The file could not be opened or read.
    #[error("{path}: {source}")]
    Io {
        /// File.
        path: PathBuf,
        /// Cause.
        source: io::Error,
    },
    /// A column is missing from the header.
    #[error(
        "{path}: no column `{column}` in the header (is this a `blade_sim run` timeseries.csv?)"
    )]
    MissingColumn {
        /// File.
        path: PathBuf,
        /// Column name.
        column: String,
    },
    /// A row that does not parse.
    #[error("{path}, line {line}: {message}")]
    BadRow {
        /// File.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// Time steps that are not uniform.
    #[error(
        "{path}, line {line}: time {found} s is off the uniform grid ({expected} s expected); \
         the analyses need uniformly sampled output"
    )]
    NotUniform {
        /// File.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// Time expected (s).
        expected: f64,
        /// Time found (s).
        found: f64,
    },
    /// Fewer than two rows.
    #[error("{path}: {rows} data rows; at least 2 are needed")]
    TooShort {
        /// File.
        path: PathBuf,
        /// Rows found.
        rows: usize,
    },
}

/// The bladed disc's time series: a file per blade (`blade_000.csv`, … in a directory), each
/// with [`SECTOR_COLUMNS`]; every sample it is given (thin it with `session::Every`). Its
/// lifecycle is the files' together: committed all, or none left.
pub struct DiscCsv {
    files: Vec<CsvWriter<SectorRow>>,
}

impl DiscCsv {
    /// The file of blade `j` in `dir`.
    pub fn blade_file(dir: &Path, j: usize) -> PathBuf {
        dir.join(format!("blade_{j:03}.csv"))
    }

    /// Creates the `blades` files in `dir` (which exists) and writes their headers; on a
    /// failure (a full disk, or more files than the process may hold open: each is open until
    /// the run ends) none is left, and the error names the file.
    pub fn create(dir: &Path, blades: usize) -> io::Result<Self> {
        // 64 KiB each: 144 blades hold 9 MB of buffers, not 144 MB.
        let files = (0..blades)
            .map(|j| {
                let path = Self::blade_file(dir, j);
                CsvWriter::buffered(&path, SECTOR_COLUMNS, 1 << 16)
                    .map_err(|e| io::Error::new(e.kind(), format!("{}: {e}", path.display())))
            })
            .collect::<io::Result<Vec<_>>>()?;
        Ok(Self { files })
    }
}

impl Sink<DiscSimulation> for DiscCsv {
    fn sample(&mut self, _step: u64, s: &DiscSample) -> Result<(), SinkError> {
        for (j, f) in self.files.iter_mut().enumerate() {
            f.write(&SectorRow::of(s, j))
                .map_err(|e| SinkError::file(&f.path, e))?;
        }
        Ok(())
    }
    fn finish(&mut self) -> Result<(), SinkError> {
        for i in 0..self.files.len() {
            let f = &mut self.files[i];
            if let Err(e) = f.commit() {
                let e = SinkError::file(&f.path, e);
                self.abandon();
                return Err(e);
            }
        }
        Ok(())
    }
    fn abandon(&mut self) {
        for f in &mut self.files {
            f.discard();
        }
    }
}

/// Reads a `timeseries.csv` written by [`CsvWriter`] into a [`Record`] (every column; the
/// undamped velocity is not in the file, so `undamped_v1` stays empty). The time column must
/// be uniform to 1e-6 of a sample interval.
pub fn read_timeseries(path: &Path) -> Result<Record, ReadError> {
    read_columns(path, BLADE_COLUMNS)
}

/// Reads one blade's file of the bladed disc (`blades/blade_NNN.csv`, [`DiscCsv`]) into a
/// [`Record`]: the blade's and its damper's displacements and velocities, the damper's normal
/// load and the undamped disc's blade (the contacts' forces and states stay in the file).
pub fn read_blade_timeseries(path: &Path) -> Result<Record, ReadError> {
    read_columns(path, SECTOR_COLUMNS)
}

/// Reads a CSV of `columns` (its first the time) into a [`Record`]: each column the record
/// has a signal of, and a label `contact_state`.
fn read_columns<S>(path: &Path, columns: &[Column<S>]) -> Result<Record, ReadError> {
    let io_err = |source| ReadError::Io {
        path: path.to_path_buf(),
        source,
    };
    let file = File::open(path).map_err(io_err)?;
    let mut reader = csv::Reader::from_reader(io::BufReader::with_capacity(1 << 20, file));
    let header = reader
        .headers()
        .map_err(|e| io_err(io::Error::other(e)))?
        .clone();
    let column = |name: String| {
        header
            .iter()
            .position(|h| h == name)
            .ok_or(ReadError::MissingColumn {
                path: path.to_path_buf(),
                column: name,
            })
    };
    // The time column sets the grid; every other column of the table that the record keeps
    // is read into it, the contact state as its label.
    let time_column = &columns[0];
    let c_time = column(time_column.header())?;
    let mut record = Record::default();
    let mut numeric = Vec::new();
    let mut c_state = None;
    for c in &columns[1..] {
        match c.value {
            ColumnValue::Number(_) if record.signal_mut(c.name).is_some() => {
                numeric.push((c.name, column(c.header())?));
            }
            ColumnValue::Label { .. } if c.name == "contact_state" => {
                c_state = Some(column(c.header())?);
            }
            _ => {}
        }
    }
    let mut times = Vec::new();
    let mut row = csv::StringRecord::new();
    let mut line = 1;
    loop {
        match reader.read_record(&mut row) {
            Ok(false) => break,
            Ok(true) => {}
            Err(e) => {
                return Err(ReadError::BadRow {
                    path: path.to_path_buf(),
                    line: line + 1,
                    message: e.to_string(),
                });
            }
        }
        line += 1;
        let bad = |message: String| ReadError::BadRow {
            path: path.to_path_buf(),
            line,
            message,
        };
        let number = |i: usize| -> Result<f64, ReadError> {
            let text = row.get(i).unwrap_or("");
            text.trim()
                .parse::<f64>()
                .map_err(|_| bad(format!("`{text}` in column {} is not a number", &header[i])))
        };
        // Every value finite but the undamped blade's (NaN without the baseline).
        let finite = |i: usize, nan_allowed: bool| -> Result<f64, ReadError> {
            let x = number(i)?;
            if x.is_finite() || (nan_allowed && x.is_nan()) {
                Ok(x)
            } else {
                Err(bad(format!(
                    "{x} in column {}: a finite number is needed",
                    &header[i]
                )))
            }
        };
        times.push(finite(c_time, false)?);
        for &(name, i) in &numeric {
            if let Some((values, nan_allowed)) = record.signal_mut(name) {
                values.push(finite(i, nan_allowed)?);
            }
        }
        if let Some(i) = c_state {
            let label = row.get(i).unwrap_or("");
            record
                .contact
                .push(ContactKind::from_name(label).ok_or_else(|| {
                    bad(format!(
                        "contact state `{label}`: expected one of {}",
                        ContactKind::NAMES.join(", ")
                    ))
                })?);
        }
    }
    if times.len() < 2 {
        return Err(ReadError::TooShort {
            path: path.to_path_buf(),
            rows: times.len(),
        });
    }
    let start = times[0];
    let interval = (times[times.len() - 1] - start) / (times.len() - 1) as f64;
    if interval <= 0.0 {
        return Err(ReadError::BadRow {
            path: path.to_path_buf(),
            line: times.len() + 1,
            message: format!(
                "time_s goes from {start} s to {} s over {} rows: it must increase by a constant \
                 step",
                times[times.len() - 1],
                times.len()
            ),
        });
    }
    for (i, &t) in times.iter().enumerate() {
        let expected = start + i as f64 * interval;
        if (t - expected).abs() > 1e-6 * interval + 1e-12 * t.abs() {
            return Err(ReadError::NotUniform {
                path: path.to_path_buf(),
                line: i + 2,
                expected,
                found: t,
            });
        }
    }
    record.start_time = start;
    record.interval = interval;
    Ok(record)
}

/// The file an output is written to before it is renamed into place: `path` with `.part`
/// added (`timeseries.csv.part`).
pub fn part_path(path: &Path) -> PathBuf {
    let mut part = path.as_os_str().to_owned();
    part.push(".part");
    PathBuf::from(part)
}

/// Writes `text` to `path` through a `.part` file renamed into place; on failure (a full
/// disk) the partial file is removed and nothing is left at `path`'s `.part`.
pub fn write_text(path: &Path, text: &str) -> io::Result<()> {
    let part = part_path(path);
    let written = std::fs::write(&part, text).and_then(|()| std::fs::rename(&part, path));
    if written.is_err() {
        let _ = std::fs::remove_file(&part);
    }
    written
}

/// Most bytes `timeseries.csv` takes for `rows` rows: the header and [`MAX_CSV_ROW_BYTES`] a row.
pub fn csv_size_bound(rows: u64) -> u64 {
    let header = csv_header(BLADE_COLUMNS)
        .iter()
        .map(|c| c.len() as u64 + 1)
        .sum::<u64>();
    rows.saturating_mul(MAX_CSV_ROW_BYTES)
        .saturating_add(header)
}

/// Most bytes one row of `timeseries.csv` takes ([`max_row_bytes`] of the blade's columns).
/// Rows of a typical run take about 250.
pub const MAX_CSV_ROW_BYTES: u64 = max_row_bytes(BLADE_COLUMNS);

/// Most bytes one CSV row of `columns` takes: a number at most 24 characters
/// (`-2.2250738585072014e-308`), a label its longest name, each with its comma (the last with
/// the newline).
pub const fn max_row_bytes<S>(columns: &[Column<S>]) -> u64 {
    let mut bytes = 0;
    let mut i = 0;
    while i < columns.len() {
        bytes += 1 + match &columns[i].value {
            ColumnValue::Number(_) => 24,
            ColumnValue::Label { names, .. } => {
                let (mut longest, mut k) = (0, 0);
                while k < names.len() {
                    if names[k].len() > longest {
                        longest = names[k].len();
                    }
                    k += 1;
                }
                longest as u64
            }
        };
        i += 1;
    }
    bytes
}

/// Bytes free for an unprivileged writer on the file system that holds `path` (or its nearest
/// existing ancestor), if it can be asked.
pub fn free_bytes(path: &Path) -> Option<u64> {
    // A relative path's last ancestor is "": the working directory.
    let dir = path
        .ancestors()
        .map(|a| {
            if a.as_os_str().is_empty() {
                Path::new(".")
            } else {
                a
            }
        })
        .find(|a| a.exists())?;
    let s = rustix::fs::statvfs(dir).ok()?;
    Some(s.f_bavail.saturating_mul(s.f_frsize))
}

/// Writes a CSV table (header, then rows of already formatted fields) to `path`, atomically.
pub fn write_table(path: &Path, header: &[&str], rows: &[Vec<String>]) -> io::Result<()> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(header)?;
    for r in rows {
        w.write_record(r)?;
    }
    let bytes = w
        .into_inner()
        .map_err(|e| io::Error::other(e.to_string()))?;
    write_text(path, &String::from_utf8_lossy(&bytes))
}

/// A number as a CSV field: the shortest form that reads back to the same f64 (plain decimal
/// for magnitudes from 1e-4 to 1e7, else with an exponent); empty for NaN.
pub fn field(x: f64) -> String {
    if x.is_nan() {
        String::new()
    } else if x == 0.0 || (1e-4..1e7).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// The parameters of a run as a ROS 2 parameters file, with a header saying what it is
/// (`parameters.yaml` of `blade_sim run --out`, which `blade_sim analyze` reads back).
pub fn parameters_file(params: &impl crate::config::ParameterSet) -> String {
    format!(
        "# The parameters of this run (blade_sim {}); `blade_sim run --params` reads it back.\n{}",
        env!("CARGO_PKG_VERSION"),
        params.to_yaml("/**")
    )
}

/// Reads a parameters file's text from `reader` (the core only parses it, `config`): at most
/// [`crate::config::MAX_PARAMETERS_FILE_BYTES`] + 1
/// bytes are read, so that an endless input (`/dev/zero`) or a huge file is refused after
/// 1 MiB instead of read whole. Errors: `FileTooLarge` past the limit, `InvalidData` for text
/// that is not UTF-8; the caller adds the file's name.
pub fn read_parameters(reader: impl std::io::Read) -> std::io::Result<String> {
    use std::io::Read;
    let mut bytes = Vec::new();
    reader
        .take(crate::config::MAX_PARAMETERS_FILE_BYTES as u64 + 1)
        .read_to_end(&mut bytes)?;
    if bytes.len() > crate::config::MAX_PARAMETERS_FILE_BYTES {
        return Err(std::io::Error::new(
            std::io::ErrorKind::FileTooLarge,
            crate::config::yaml::too_large(crate::config::MAX_PARAMETERS_FILE_BYTES as u64, true),
        ));
    }
    String::from_utf8(bytes).map_err(|e| {
        std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!(
                "not UTF-8 text (byte {} is not part of a UTF-8 character)",
                e.utf8_error().valid_up_to()
            ),
        )
    })
}

#[cfg(test)]
mod lifecycle_tests {
    use super::*;
    use crate::integrator::Simulation;

    #[test]
    fn a_csv_is_committed_on_finish_and_gone_once_abandoned() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("timeseries.csv");
        let sample = Simulation::new(
            crate::config::Parameters::default().model(),
            crate::config::Parameters::default().drive(),
            crate::config::Parameters::default().integration(),
        )
        .sample();
        // Dropped unfinished: nothing is left.
        let mut w = CsvWriter::create(&path).unwrap();
        Sink::<Simulation>::sample(&mut w, 0, &sample).unwrap();
        assert!(part_path(&path).exists());
        drop(w);
        assert!(!part_path(&path).exists() && !path.exists());
        // Finished: the file is in place, and stays when the writer is dropped.
        let mut w = CsvWriter::create(&path).unwrap();
        Sink::<Simulation>::sample(&mut w, 0, &sample).unwrap();
        Sink::<Simulation>::finish(&mut w).unwrap();
        assert!(path.exists() && !part_path(&path).exists());
        // Abandoned after it committed (a later sink failed): the run leaves nothing.
        Sink::<Simulation>::abandon(&mut w);
        assert!(!path.exists());
        drop(w);
        let mut w = CsvWriter::create(&path).unwrap();
        Sink::<Simulation>::finish(&mut w).unwrap();
        drop(w);
        assert!(path.exists(), "a committed file outlives its writer");
    }
}
