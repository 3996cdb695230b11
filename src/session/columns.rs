//! A system's outputs as named columns with units: one table per system, from which a shell's
//! files follow (the CSV header, its rows and its size bound, the reader of the CSV, the docs'
//! column table) without a second list.

use crate::integrator::{DiscSample, Sample, SectorSample};
use crate::model::ContactKind;

/// One output quantity of a system's sample.
pub struct Column<S> {
    /// The quantity's name (`y1`, `normal_load`, `contact_state`).
    pub name: &'static str,
    /// Its SI unit as written in the docs (`m`, `m/s`, `N`, `rad/s²`); empty for a label.
    pub unit: &'static str,
    /// What it is.
    pub description: &'static str,
    /// The field of the system's messages that carries it (`blade_displacement` of
    /// `BladeState` and `BladeStateBatch`); `None` for the time, which is their header's stamp.
    pub field: Option<&'static str>,
    /// How a sample gives it.
    pub value: ColumnValue<S>,
}

/// A column's value in a sample.
pub enum ColumnValue<S> {
    /// A number in the column's unit.
    Number(fn(&S) -> f64),
    /// A state, one of `names`: the CSV writes its name, the messages its index.
    Label {
        /// The sample's state, as its index in `names`.
        of: fn(&S) -> usize,
        /// Every state it can be.
        names: &'static [&'static str],
    },
}

impl<S> Column<S> {
    /// The column's value in `sample` as a number: a number as it is, a label as its index in
    /// `names` (what the messages carry: `contact_state` 0 stick, 1 slip, 2 separated).
    pub fn number(&self, sample: &S) -> f64 {
        match &self.value {
            ColumnValue::Number(f) => f(sample),
            ColumnValue::Label { of, .. } => of(sample) as f64,
        }
    }

    /// The column's header in a CSV file: the name, then the unit spelt for an identifier
    /// (`y1_m`, `v1_m_per_s`, `disc_acceleration_rad_per_s2`, `normal_load_n`); a label's is
    /// its name (`contact_state`).
    pub fn header(&self) -> String {
        if self.unit.is_empty() {
            return self.name.to_string();
        }
        let mut h = format!("{}_", self.name);
        for c in self.unit.chars() {
            match c {
                '/' => h.push_str("_per_"),
                '²' => h.push('2'),
                '³' => h.push('3'),
                '·' | ' ' => h.push('_'),
                c => h.extend(c.to_lowercase()),
            }
        }
        h
    }
}

/// The time column of a system's table (the messages carry it as their header's stamp).
const fn time_column<S>(of: fn(&S) -> f64) -> Column<S> {
    Column {
        name: "time",
        unit: "s",
        description: "simulated time t",
        field: None,
        value: ColumnValue::Number(of),
    }
}

/// The disc's speed ω, carried by message field `field`.
const fn disc_speed_column<S>(field: Option<&'static str>, of: fn(&S) -> f64) -> Column<S> {
    Column {
        name: "disc_speed",
        unit: "rad/s",
        description: "ω",
        field,
        value: ColumnValue::Number(of),
    }
}

/// The disc's acceleration α, carried by message field `field`.
const fn disc_acceleration_column<S>(field: Option<&'static str>, of: fn(&S) -> f64) -> Column<S> {
    Column {
        name: "disc_acceleration",
        unit: "rad/s²",
        description: "α",
        field,
        value: ColumnValue::Number(of),
    }
}

/// The columns of the paper's blade and damper ([`Sample`]), in the order of `timeseries.csv`.
pub const BLADE_COLUMNS: &[Column<Sample>] = &[
    time_column(|s| s.time),
    Column {
        name: "y1",
        unit: "m",
        description: "blade displacement relative to the disc",
        field: Some("blade_displacement"),
        value: ColumnValue::Number(|s| s.y1),
    },
    Column {
        name: "v1",
        unit: "m/s",
        description: "blade velocity ẏ1",
        field: Some("blade_velocity"),
        value: ColumnValue::Number(|s| s.v1),
    },
    Column {
        name: "y2",
        unit: "m",
        description: "damper displacement relative to the disc",
        field: Some("damper_displacement"),
        value: ColumnValue::Number(|s| s.y2),
    },
    Column {
        name: "v2",
        unit: "m/s",
        description: "damper velocity ẏ2",
        field: Some("damper_velocity"),
        value: ColumnValue::Number(|s| s.v2),
    },
    Column {
        name: "relative_displacement",
        unit: "m",
        description: "y1 − y2 (the abscissa of the hysteresis loop)",
        field: Some("relative_displacement"),
        value: ColumnValue::Number(|s| s.relative_displacement()),
    },
    Column {
        name: "normal_load",
        unit: "N",
        description: "N, eq. (5)",
        field: Some("normal_load"),
        value: ColumnValue::Number(|s| s.normal_load),
    },
    Column {
        name: "friction_force",
        unit: "N",
        description: "f1, eq. (7)",
        field: Some("friction_force"),
        value: ColumnValue::Number(|s| s.friction_force),
    },
    Column {
        name: "contact_state",
        unit: "",
        description: "`stick`, `slip` or `separated`",
        field: Some("contact_state"),
        value: ColumnValue::Label {
            of: |s| s.contact as usize,
            names: ContactKind::NAMES,
        },
    },
    disc_speed_column(Some("disc_speed"), |s| s.disc_speed),
    disc_acceleration_column(Some("disc_acceleration"), |s| s.disc_acceleration),
    Column {
        name: "excitation_force",
        unit: "N",
        description: "Q1",
        field: Some("excitation_force"),
        value: ColumnValue::Number(|s| s.excitation_force),
    },
    Column {
        name: "undamped_y1",
        unit: "m",
        description: "y1 of the undamped blade (NaN with `simulation.baseline: false`)",
        field: Some("undamped_blade_displacement"),
        value: ColumnValue::Number(|s| s.undamped_y1),
    },
];

/// One blade's row of the bladed disc's time series: sector j of a [`DiscSample`] with the
/// disc's time and speed (what `blade_sim disc run` writes to `blades/blade_NNN.csv`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SectorRow {
    /// Time t (s).
    pub time: f64,
    /// Disc speed ω (rad/s).
    pub disc_speed: f64,
    /// Disc acceleration α (rad/s²).
    pub disc_acceleration: f64,
    /// Blade j, damper j and its contacts.
    pub sector: SectorSample,
}

impl SectorRow {
    /// Sector `j` of `s`.
    pub fn of(s: &DiscSample, j: usize) -> Self {
        Self {
            time: s.time,
            disc_speed: s.disc_speed,
            disc_acceleration: s.disc_acceleration,
            sector: s.sectors[j],
        }
    }
}

/// The columns of the bladed disc's sample that are the disc's, not a blade's.
pub const DISC_COLUMNS: &[Column<DiscSample>] = &[
    time_column(|s| s.time),
    disc_speed_column(Some("disc_speed"), |s| s.disc_speed),
    disc_acceleration_column(Some("disc_acceleration"), |s| s.disc_acceleration),
];

/// The columns of blade j's file of the bladed disc ([`SectorRow`]): blade j, damper j (between
/// blade j and blade j+1) and its two contacts A (with blade j) and B (with blade j+1).
pub const SECTOR_COLUMNS: &[Column<SectorRow>] = &[
    time_column(|s| s.time),
    Column {
        name: "y1",
        unit: "m",
        description: "blade j's displacement relative to the disc",
        field: Some("blade_displacement"),
        value: ColumnValue::Number(|s| s.sector.y1),
    },
    Column {
        name: "v1",
        unit: "m/s",
        description: "blade j's velocity",
        field: Some("blade_velocity"),
        value: ColumnValue::Number(|s| s.sector.v1),
    },
    Column {
        name: "y2",
        unit: "m",
        description: "damper j's displacement relative to the disc",
        field: Some("damper_displacement"),
        value: ColumnValue::Number(|s| s.sector.y2),
    },
    Column {
        name: "v2",
        unit: "m/s",
        description: "damper j's velocity",
        field: Some("damper_velocity"),
        value: ColumnValue::Number(|s| s.sector.v2),
    },
    Column {
        name: "normal_load",
        unit: "N",
        description: "damper j's normal load N_j, half on each contact",
        field: Some("normal_load"),
        value: ColumnValue::Number(|s| s.sector.normal_load),
    },
    Column {
        name: "friction_force_a",
        unit: "N",
        description: "contact A's friction force f_A,j (damper j on blade j)",
        field: Some("friction_force_a"),
        value: ColumnValue::Number(|s| s.sector.friction_force[0]),
    },
    Column {
        name: "friction_force_b",
        unit: "N",
        description: "contact B's friction force f_B,j (damper j on blade j+1)",
        field: Some("friction_force_b"),
        value: ColumnValue::Number(|s| s.sector.friction_force[1]),
    },
    Column {
        name: "contact_state_a",
        unit: "",
        description: "contact A: `stick`, `slip` or `separated`",
        field: Some("contact_state_a"),
        value: ColumnValue::Label {
            of: |s| s.sector.contact[0] as usize,
            names: ContactKind::NAMES,
        },
    },
    Column {
        name: "contact_state_b",
        unit: "",
        description: "contact B: `stick`, `slip` or `separated`",
        field: Some("contact_state_b"),
        value: ColumnValue::Label {
            of: |s| s.sector.contact[1] as usize,
            names: ContactKind::NAMES,
        },
    },
    disc_speed_column(None, |s| s.disc_speed),
    disc_acceleration_column(None, |s| s.disc_acceleration),
    Column {
        name: "excitation_force",
        unit: "N",
        description: "Q_j = F0 sin(ψ + 2π n j / N)",
        field: Some("excitation_force"),
        value: ColumnValue::Number(|s| s.sector.excitation_force),
    },
    Column {
        name: "undamped_y1",
        unit: "m",
        description: "blade j of the undamped disc (NaN with `simulation.baseline: false`)",
        field: Some("undamped_blade_displacement"),
        value: ColumnValue::Number(|s| s.sector.undamped_y1),
    },
    Column {
        name: "undamped_v1",
        unit: "m/s",
        description: "its velocity (NaN with `simulation.baseline: false`)",
        field: Some("undamped_blade_velocity"),
        value: ColumnValue::Number(|s| s.sector.undamped_v1),
    },
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn headers_spell_the_unit_for_an_identifier() {
        let headers: Vec<String> = BLADE_COLUMNS.iter().map(Column::header).collect();
        assert_eq!(
            headers,
            [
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
            ]
        );
    }

    #[test]
    fn every_contact_state_is_a_label_of_the_table() {
        let Some(ColumnValue::Label { names, .. }) = BLADE_COLUMNS
            .iter()
            .find(|c| c.name == "contact_state")
            .map(|c| &c.value)
        else {
            panic!("no contact_state label")
        };
        for (i, k) in ContactKind::ALL.into_iter().enumerate() {
            assert_eq!(k as usize, i);
            assert_eq!(ContactKind::from_name(names[i]), Some(k));
        }
        assert_eq!(names.len(), ContactKind::ALL.len());
        assert_eq!(ContactKind::from_name("stuck"), None);
    }
}
