//! Explicit parallelism, passed by the caller (in the style of faer).
//!
//! Every per-particle loop in the crate is a *gather*: particle `i` reads its neighbours
//! and writes only its own slot. The serial and the parallel loop therefore perform the
//! same floating-point operations in the same order per slot, and their results are
//! bit-identical.

/// How per-particle loops run.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "snake_case")
)]
#[non_exhaustive]
pub enum Parallelism {
    /// One thread.
    #[default]
    Serial,
    /// Rayon's global thread pool. The variant exists with or without the feature
    /// `rayon` (features are additive); without it, [`SolverParams::validate`] (and so
    /// the builder) rejects it with [`ShellError::InvalidParameter`] naming
    /// `parallelism`, instead of running serially behind the caller's back.
    ///
    /// [`SolverParams::validate`]: crate::solve::SolverParams::validate
    /// [`ShellError::InvalidParameter`]: crate::ShellError::InvalidParameter
    Rayon,
}

impl Parallelism {
    /// Whether this build can run it (`Rayon` needs the feature `rayon`).
    pub fn is_available(self) -> bool {
        match self {
            Parallelism::Serial => true,
            Parallelism::Rayon => cfg!(feature = "rayon"),
        }
    }
}

/// Minimum particles per task for the parallel loops.
#[cfg(feature = "rayon")]
const CHUNK: usize = 256;

/// Run `f(i, &mut out[i])` for every `i`.
#[inline]
pub fn for_each<T, F>(par: Parallelism, out: &mut [T], f: F)
where
    T: Send,
    F: Fn(usize, &mut T) + Sync + Send,
{
    match par {
        Parallelism::Serial => out.iter_mut().enumerate().for_each(|(i, o)| f(i, o)),
        // rejected by SolverParams::validate without the feature; serial if reached
        #[cfg(not(feature = "rayon"))]
        Parallelism::Rayon => out.iter_mut().enumerate().for_each(|(i, o)| f(i, o)),
        #[cfg(feature = "rayon")]
        Parallelism::Rayon => {
            use rayon::prelude::*;
            out.par_iter_mut()
                .with_min_len(CHUNK)
                .enumerate()
                .for_each(|(i, o)| f(i, o))
        }
    }
}

/// Run `f(i, &mut a[i], &mut b[i])` for every `i` (`a` and `b` of equal length).
#[inline]
pub fn for_each2<T, U, F>(par: Parallelism, a: &mut [T], b: &mut [U], f: F)
where
    T: Send,
    U: Send,
    F: Fn(usize, &mut T, &mut U) + Sync + Send,
{
    debug_assert_eq!(a.len(), b.len());
    match par {
        Parallelism::Serial => a
            .iter_mut()
            .zip(b.iter_mut())
            .enumerate()
            .for_each(|(i, (x, y))| f(i, x, y)),
        #[cfg(not(feature = "rayon"))]
        Parallelism::Rayon => a
            .iter_mut()
            .zip(b.iter_mut())
            .enumerate()
            .for_each(|(i, (x, y))| f(i, x, y)),
        #[cfg(feature = "rayon")]
        Parallelism::Rayon => {
            use rayon::prelude::*;
            a.par_iter_mut()
                .zip(b.par_iter_mut())
                .with_min_len(CHUNK)
                .enumerate()
                .for_each(|(i, (x, y))| f(i, x, y))
        }
    }
}
