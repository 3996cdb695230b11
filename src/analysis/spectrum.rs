//! Amplitude spectra of the steady state over a whole number of excitation periods (paper
//! Fig. 6 and 8), and the table of harmonics in multiples of the excitation frequency
//! `f_e = 1/T` (= ω0/2π for engine order 1).
//!
//! The spectrum is the DFT (rustfft) of the last `N_s` samples of the steady part, with
//! `N_s = round(K·T/Δt)` for a whole number `K` of periods; `K` is chosen among
//! `⌈K_max/2⌉ … K_max` (`K_max` whole periods fit after t0, at most [`MAX_PERIODS`]) to make
//! `K·T/Δt` closest to an integer, so the sampling is coherent: harmonic `j` falls on bin
//! `j·K` and there is no leakage, with a rectangular window. Amplitudes are single-sided,
//! `A_m = 2|X_m|/N_s` (`A_0 = |X_0|/N_s`, the mean), in the signal's unit.

use super::AnalysisError;
use super::steady_state::Signal;
use rustfft::FftPlanner;
use rustfft::num_complex::Complex;

/// Most periods in one spectrum.
pub const MAX_PERIODS: usize = 256;

/// A single-sided amplitude spectrum.
#[derive(Debug, Clone, PartialEq)]
pub struct Spectrum {
    /// Bin spacing Δf = 1/(N_s Δt) (Hz).
    pub resolution: f64,
    /// Amplitude of bin m at frequency m·Δf (signal unit), m = 0 … N_s/2.
    pub amplitudes: Vec<f64>,
    /// Whole periods K analysed.
    pub periods: usize,
    /// Samples N_s analysed.
    pub samples: usize,
    /// Start of the analysed span (s).
    pub start_time: f64,
    /// Excitation frequency f_e = 1/T (Hz).
    pub excitation_frequency: f64,
}

/// One harmonic of the excitation frequency.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Harmonic {
    /// Order j (frequency j·f_e).
    pub order: usize,
    /// Frequency j·f_e (Hz).
    pub frequency: f64,
    /// Amplitude (signal unit).
    pub amplitude: f64,
    /// Amplitude relative to the fundamental (-).
    pub relative: f64,
}

impl Spectrum {
    /// The spectrum of `signal` over whole periods of `period` (s) from `from` (s, usually t0)
    /// to the end.
    pub fn new(signal: &Signal<'_>, period: f64, from: f64) -> Result<Self, AnalysisError> {
        let y = signal.values;
        let dt = signal.interval;
        let end = signal.time(y.len().saturating_sub(1));
        let available = end - from.max(signal.start_time);
        let k_max = ((available / period + 1e-9).floor() as usize).min(MAX_PERIODS);
        if k_max == 0 {
            return Err(AnalysisError::SteadyPartTooShort {
                what: "a spectrum",
                needed: period,
                available,
            });
        }
        let per = period / dt;
        let k = (k_max.div_ceil(2)..=k_max)
            .min_by(|&a, &b| {
                let fa = (a as f64 * per - (a as f64 * per).round()).abs();
                let fb = (b as f64 * per - (b as f64 * per).round()).abs();
                fa.total_cmp(&fb).then(b.cmp(&a))
            })
            .unwrap_or(k_max);
        let samples = ((k as f64 * per).round() as usize).min(y.len());
        let first = y.len() - samples;
        let mut buffer: Vec<Complex<f64>> =
            y[first..].iter().map(|&v| Complex::new(v, 0.0)).collect();
        FftPlanner::new()
            .plan_fft_forward(samples)
            .process(&mut buffer);
        let scale = 1.0 / samples as f64;
        let amplitudes = buffer[..samples / 2 + 1]
            .iter()
            .enumerate()
            .map(|(m, x)| {
                if m == 0 {
                    x.norm() * scale
                } else {
                    2.0 * x.norm() * scale
                }
            })
            .collect();
        Ok(Self {
            resolution: 1.0 / (samples as f64 * dt),
            amplitudes,
            periods: k,
            samples,
            start_time: signal.time(first),
            excitation_frequency: 1.0 / period,
        })
    }

    /// Frequency of bin m (Hz).
    pub fn frequency(&self, m: usize) -> f64 {
        m as f64 * self.resolution
    }

    /// Amplitude at the bin nearest `frequency` (Hz) (0 beyond the Nyquist frequency).
    pub fn amplitude_at(&self, frequency: f64) -> f64 {
        let m = (frequency / self.resolution).round() as usize;
        self.amplitudes.get(m).copied().unwrap_or(0.0)
    }

    /// Harmonics 1 … `count` of the excitation frequency.
    pub fn harmonics(&self, count: usize) -> Vec<Harmonic> {
        let fundamental = self.amplitude_at(self.excitation_frequency);
        (1..=count)
            .map(|j| {
                let frequency = j as f64 * self.excitation_frequency;
                let amplitude = self.amplitude_at(frequency);
                Harmonic {
                    order: j,
                    frequency,
                    amplitude,
                    relative: if fundamental > 0.0 {
                        amplitude / fundamental
                    } else {
                        f64::NAN
                    },
                }
            })
            .collect()
    }

    /// Largest amplitude (signal unit) away from every harmonic bin and DC: what is neither a
    /// multiple of f_e nor the mean (subharmonics, fractional frequencies, noise, leakage).
    pub fn largest_non_harmonic(&self) -> f64 {
        let per = self.excitation_frequency / self.resolution;
        self.amplitudes
            .iter()
            .enumerate()
            .skip(1)
            .filter(|&(m, _)| {
                let j = m as f64 / per;
                (j - j.round()).abs() * per > 0.5
            })
            .map(|(_, &a)| a)
            .fold(0.0, f64::max)
    }
}

/// Summary of the harmonic content: largest even and odd harmonics relative to the
/// fundamental, over orders 2 … `count`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HarmonicContent {
    /// Amplitude of the fundamental (signal unit).
    pub fundamental: f64,
    /// Largest even harmonic / fundamental (-).
    pub largest_even: f64,
    /// Order of that even harmonic.
    pub largest_even_order: usize,
    /// Largest odd harmonic of order ≥ 3 / fundamental (-).
    pub largest_odd: f64,
    /// Order of that odd harmonic.
    pub largest_odd_order: usize,
    /// Largest amplitude off the harmonics (and DC) / fundamental (-).
    pub largest_non_harmonic: f64,
}

impl HarmonicContent {
    /// From a spectrum, over harmonics up to `count`.
    pub fn new(spectrum: &Spectrum, count: usize) -> Self {
        let h = spectrum.harmonics(count);
        let best = |even: bool| {
            h.iter()
                .filter(|x| x.order >= 2 && (x.order % 2 == 0) == even)
                .max_by(|a, b| a.relative.total_cmp(&b.relative))
                .map_or((0.0, 0), |x| (x.relative, x.order))
        };
        let (largest_even, largest_even_order) = best(true);
        let (largest_odd, largest_odd_order) = best(false);
        let fundamental = h.first().map_or(0.0, |x| x.amplitude);
        Self {
            fundamental,
            largest_even,
            largest_even_order,
            largest_odd,
            largest_odd_order,
            largest_non_harmonic: if fundamental > 0.0 {
                spectrum.largest_non_harmonic() / fundamental
            } else {
                f64::NAN
            },
        }
    }
}
