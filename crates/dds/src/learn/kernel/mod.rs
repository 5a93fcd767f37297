//! The learners' inner loops, one file per vector path, and the one typed
//! choice of path that both learners use.
//!
//! [`KernelPath`] is the best path this CPU has, or the one named by the
//! environment variable `DIFFEOLAB_KERNEL`, which must be exactly
//! `scalar`, `avx2` or `avx512` (anything else, or a path this CPU lacks, is
//! a [`KernelError`]). Every path computes the same sums in the same order:
//! results are bitwise identical whichever runs. The f32 learner has all
//! three; the exact 8-bit learner has `scalar` and `avx512` (AVX-512BW
//! `vpsadbw`) and runs `scalar` when `avx2` is chosen.

pub mod sad_f32;
pub mod sad_u8;

/// A vector path of the learners' inner loops.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum KernelPath {
    /// Portable code.
    Scalar,
    /// AVX2 (x86_64).
    Avx2,
    /// AVX-512F and AVX-512BW (x86_64).
    Avx512,
}

/// The environment variable that forces a path.
pub const ENV: &str = "DIFFEOLAB_KERNEL";

/// A path that cannot be used.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum KernelError {
    /// Not one of the names.
    #[error(
        "DIFFEOLAB_KERNEL = \"{0}\": must be exactly scalar, avx2 or avx512 (or unset: the best this CPU has)"
    )]
    Unknown(String),
    /// This CPU lacks it.
    #[error("DIFFEOLAB_KERNEL = {0}: this CPU does not have it; it has {1}")]
    Unavailable(&'static str, String),
}

impl KernelPath {
    /// All paths, slowest first.
    pub const ALL: [KernelPath; 3] = [KernelPath::Scalar, KernelPath::Avx2, KernelPath::Avx512];

    /// Its name, as `DIFFEOLAB_KERNEL` takes it.
    pub fn name(self) -> &'static str {
        match self {
            KernelPath::Scalar => "scalar",
            KernelPath::Avx2 => "avx2",
            KernelPath::Avx512 => "avx512",
        }
    }

    /// The path of exactly this name.
    pub fn from_name(s: &str) -> Option<KernelPath> {
        Self::ALL.into_iter().find(|k| k.name() == s)
    }

    /// Whether this CPU can run it.
    pub fn is_available(self) -> bool {
        match self {
            KernelPath::Scalar => true,
            #[cfg(target_arch = "x86_64")]
            KernelPath::Avx2 => std::is_x86_feature_detected!("avx2"),
            #[cfg(target_arch = "x86_64")]
            KernelPath::Avx512 => {
                std::is_x86_feature_detected!("avx512f")
                    && std::is_x86_feature_detected!("avx512bw")
            }
            #[cfg(not(target_arch = "x86_64"))]
            _ => false,
        }
    }

    /// The fastest path this CPU has.
    pub fn best() -> KernelPath {
        *Self::ALL
            .iter()
            .rev()
            .find(|k| k.is_available())
            .expect("scalar is always available")
    }

    /// Checked: `Some(name)` must name an available path; `None` is the best.
    pub fn choose(name: Option<&str>) -> Result<KernelPath, KernelError> {
        let Some(name) = name.filter(|n| !n.is_empty()) else {
            return Ok(Self::best());
        };
        let k = Self::from_name(name).ok_or_else(|| KernelError::Unknown(name.to_string()))?;
        if !k.is_available() {
            let have: Vec<_> = Self::ALL
                .iter()
                .filter(|k| k.is_available())
                .map(|k| k.name())
                .collect();
            return Err(KernelError::Unavailable(k.name(), have.join(", ")));
        }
        Ok(k)
    }

    /// The path `DIFFEOLAB_KERNEL` names, or the best if it is unset.
    pub fn from_env() -> Result<KernelPath, KernelError> {
        Self::choose(std::env::var(ENV).ok().as_deref())
    }

    /// The path the 8-bit learner runs for this choice.
    pub fn for_u8(self) -> KernelPath {
        match self {
            KernelPath::Avx512 => KernelPath::Avx512,
            _ => KernelPath::Scalar,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_exact_names_of_available_paths_are_taken() {
        assert_eq!(KernelPath::choose(None), Ok(KernelPath::best()));
        assert_eq!(KernelPath::choose(Some("")), Ok(KernelPath::best()));
        assert_eq!(KernelPath::choose(Some("scalar")), Ok(KernelPath::Scalar));
        for bad in ["avx512f", "AVX2", " scalar", "avx512bw", "sse2"] {
            assert_eq!(
                KernelPath::choose(Some(bad)),
                Err(KernelError::Unknown(bad.into()))
            );
        }
        for k in KernelPath::ALL {
            assert_eq!(KernelPath::choose(Some(k.name())).is_ok(), k.is_available());
        }
        assert_eq!(KernelPath::Avx2.for_u8(), KernelPath::Scalar);
    }
}
