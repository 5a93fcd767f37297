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

/// The paths the kernel tests compare on this machine, said on stderr. With
/// `CI` set, every path in `DIFFEOLAB_EXPECT_KERNELS` (comma-separated;
/// default `scalar,avx2` on x86_64, `scalar` elsewhere) must be here: a CI
/// machine that lacks one fails instead of testing less in silence.
#[cfg(test)]
pub(crate) fn tested_paths(what: &str) -> Vec<KernelPath> {
    let ran: Vec<KernelPath> = KernelPath::ALL
        .into_iter()
        .filter(|k| k.is_available())
        .collect();
    let names = |v: &[KernelPath]| v.iter().map(|k| k.name()).collect::<Vec<_>>().join(", ");
    let lacks: Vec<KernelPath> = KernelPath::ALL
        .into_iter()
        .filter(|k| !k.is_available())
        .collect();
    eprintln!(
        "{what}: tested on {}; not on this CPU: {}",
        names(&ran),
        if lacks.is_empty() {
            "none".into()
        } else {
            names(&lacks)
        }
    );
    if std::env::var_os("CI").is_some() {
        let default = if cfg!(target_arch = "x86_64") {
            "scalar,avx2"
        } else {
            "scalar"
        };
        let want = std::env::var("DIFFEOLAB_EXPECT_KERNELS").unwrap_or_else(|_| default.into());
        missing_expected(&want, &ran).map_or(Ok(()), Err).unwrap();
    }
    ran
}

/// The first path named in `want` (comma-separated) that is not in `ran`.
#[cfg(test)]
fn missing_expected(want: &str, ran: &[KernelPath]) -> Option<String> {
    want.split(',')
        .map(str::trim)
        .filter(|n| !n.is_empty())
        .find_map(|n| match KernelPath::from_name(n) {
            None => Some(format!(
                "DIFFEOLAB_EXPECT_KERNELS names {n:?}, not a kernel path"
            )),
            Some(k) if !ran.contains(&k) => Some(format!(
                "CI expects the {n} kernel path, which this CPU lacks: it would not be tested \
                 (set DIFFEOLAB_EXPECT_KERNELS to the paths this CI machine has)"
            )),
            Some(_) => None,
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_missing_expected_path_is_named() {
        let ran = [KernelPath::Scalar, KernelPath::Avx2];
        assert_eq!(missing_expected("scalar, avx2", &ran), None);
        assert_eq!(missing_expected("", &ran), None);
        assert!(
            missing_expected("scalar,avx512", &ran)
                .unwrap()
                .contains("avx512 kernel path")
        );
        assert!(missing_expected("sse", &ran).unwrap().contains("\"sse\""));
    }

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
