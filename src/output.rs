//! Writers for `blade_sim run` output: the time-series CSV. A shell, not physics: it owns the
//! file and writes to a `.part` file that is renamed on success, so an interrupted or failed run
//! leaves no truncated `timeseries.csv` behind.

use crate::integrator::Sample;
use std::fs::File;
use std::io::{self, BufWriter};
use std::path::{Path, PathBuf};

/// CSV columns, with units, in order (documented in README).
pub const CSV_COLUMNS: [&str; 13] = [
    "time_s",
    "y1_m",
    "v1_m_per_s",
    "y2_m",
    "v2_m_per_s",
    "relative_displacement_m",
    "normal_load_n",
    "friction_force_n",
    "contact_state",
    "disc_speed_rad_per_s",
    "disc_acceleration_rad_per_s2",
    "excitation_force_n",
    "undamped_y1_m",
];

/// Writes samples as CSV rows to `<path>.part`, renamed to `path` by [`CsvWriter::finish`].
pub struct CsvWriter {
    writer: csv::Writer<BufWriter<File>>,
    part: PathBuf,
    path: PathBuf,
    scratch: String,
}

impl CsvWriter {
    /// Creates the file and writes the header row.
    pub fn create(path: &Path) -> io::Result<Self> {
        let part = path.with_extension("csv.part");
        let file = File::create(&part)?;
        let mut writer = csv::Writer::from_writer(BufWriter::with_capacity(1 << 20, file));
        writer.write_record(CSV_COLUMNS)?;
        Ok(Self {
            writer,
            part,
            path: path.to_path_buf(),
            scratch: String::with_capacity(32),
        })
    }

    /// Appends one sample.
    pub fn write(&mut self, s: &Sample) -> io::Result<()> {
        use std::fmt::Write;
        let values = [
            s.time,
            s.y1,
            s.v1,
            s.y2,
            s.v2,
            s.relative_displacement(),
            s.normal_load,
            s.friction_force,
            s.disc_speed,
            s.disc_acceleration,
            s.excitation_force,
            s.undamped_y1,
        ];
        for (i, x) in values.iter().enumerate() {
            if i == 8 {
                self.writer.write_field(s.contact.name())?;
            }
            self.scratch.clear();
            // Shortest representation that reads back to the same f64.
            let _ = write!(self.scratch, "{x:e}");
            self.writer.write_field(&self.scratch)?;
        }
        self.writer.write_record(None::<&[u8]>)?;
        Ok(())
    }

    /// Flushes and renames the file into place.
    pub fn finish(self) -> io::Result<()> {
        let mut w = self.writer.into_inner().map_err(|e| e.into_error())?;
        use std::io::Write;
        w.flush()?;
        drop(w);
        std::fs::rename(&self.part, &self.path)
    }
}
