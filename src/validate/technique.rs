//! The catalogue of shadow techniques that [`super::techniques`] measures:
//! their names and settings (`NAME[:SETTING]`, as `validate --technique`
//! takes them), the chart's set of settings, and what one measurement
//! found ([`TechniqueResult`]).
//!
//! The techniques are those the lecture notes set side by side: stencil
//! shadow volumes (Crow 1977; Everitt and Kilgard 2002), shadow maps
//! (Williams 1978) with and without slope-scaled bias, percentage-closer
//! filtering (Reeves, Salesin and Cook 1987), projective shadow textures,
//! indexed shadow maps (Hourcade and Nicolas 1985), and soft shadows by
//! accumulating jittered point lights (Heckbert and Herf 1997); see
//! [`crate::render::LightMapKind`] for the light-map ones.

use std::fmt;

use crate::render::AdapterReport;
use crate::vocabulary::Precision;
use crate::vocabulary::Scheme;

/// One shadow technique at one setting.
///
/// ```
/// use shadow_volume::validate::Technique;
/// let t = Technique::parse("shadow-map:1024-nobias")?;
/// assert_eq!(t, Technique::ShadowMap { size: 1024, bias: false });
/// assert_eq!((t.name(), t.setting().as_str()), ("shadow-map", "1024-nobias"));
/// assert_eq!(Technique::parse(&t.to_string())?, t);
/// # Ok::<(), shadow_volume::validate::TechniqueParseError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Technique {
    /// Stencil shadow volumes (the crate's renderer), `volumes:PRECISION-SCHEME`
    /// (`fast|f64|exact`, `auto|closed|robust`; default `exact-auto`).
    Volumes {
        /// How facing is evaluated.
        precision: Precision,
        /// Which faces contribute.
        scheme: Scheme,
    },
    /// A shadow map of `size`² texels, one nearest tap;
    /// `shadow-map:SIZE` with the default slope-scaled bias (constant 2,
    /// slope 2), `shadow-map:SIZE-nobias` without. Default 2048.
    ShadowMap {
        /// Texels per side.
        size: u32,
        /// Slope-scaled depth bias on (constant 2, slope scale 2).
        bias: bool,
    },
    /// A projective shadow texture of `size`², `projective:SIZE`
    /// (default 2048).
    Projective {
        /// Texels per side.
        size: u32,
    },
    /// An indexed (object-id) shadow map of `size`², `id-map:SIZE`
    /// (default 2048).
    IdMap {
        /// Texels per side.
        size: u32,
    },
    /// Soft: `samples` jittered point lights over the light's sphere,
    /// accumulated (stencil volumes per sample), `jitter:N` (1..=4096,
    /// default 16).
    Jitter {
        /// Light samples.
        samples: usize,
    },
    /// Soft: a biased shadow map of `size`² with a percentage-closer
    /// filter of `(2 radius + 1)²` bilinear taps from the light's centre,
    /// `pcf:SIZE-RADIUS` (default `2048-2`).
    Pcf {
        /// Texels per side.
        size: u32,
        /// Filter radius in texels (1..=16).
        radius: u32,
    },
}

/// A `--technique` value that names no technique or setting.
///
/// ```
/// use shadow_volume::validate::Technique;
/// let e = Technique::parse("ray-tracing").unwrap_err();
/// assert!(e.to_string().contains("ray-tracing"));
/// ```
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("technique {given:?}: {why} (`--technique list` prints them)")]
pub struct TechniqueParseError {
    /// What was given.
    pub given: String,
    /// What is wrong with it.
    pub why: String,
}

/// The names [`Technique::parse`] knows, with their setting syntax and a
/// line each: what `--technique list` prints.
pub const TECHNIQUE_NAMES: [(&str, &str, &str); 6] = [
    (
        "volumes",
        "PRECISION-SCHEME",
        "stencil shadow volumes; fast|f64|exact, auto|closed|robust (exact-auto)",
    ),
    (
        "shadow-map",
        "SIZE[-nobias]",
        "shadow map, one tap, slope-scaled bias unless -nobias (2048)",
    ),
    (
        "projective",
        "SIZE",
        "projective shadow texture: casters onto receivers, no self-shadowing (2048)",
    ),
    (
        "id-map",
        "SIZE",
        "indexed shadow map: object ids instead of depths (2048)",
    ),
    (
        "jitter",
        "N",
        "soft: N jittered point lights accumulated, vs the CPU fraction (16)",
    ),
    (
        "pcf",
        "SIZE-RADIUS",
        "soft: shadow map with (2R+1)^2 bilinear PCF taps (2048-2)",
    ),
];

/// The largest [`Technique::Jitter`] sample count.
pub const MAX_JITTER_SAMPLES: usize = 4096;

/// The largest map side [`Technique::parse`] accepts (the adapter may
/// allow less; the renderer checks).
pub const MAX_MAP_SIZE: u32 = 16384;

impl Technique {
    /// Parses `NAME[:SETTING]` (see [`TECHNIQUE_NAMES`]).
    ///
    /// # Errors
    ///
    /// [`TechniqueParseError`] for an unknown name or a setting out of
    /// range.
    ///
    /// ```
    /// use shadow_volume::validate::Technique;
    /// use shadow_volume::{Precision, Scheme};
    /// assert_eq!(
    ///     Technique::parse("volumes:f64-closed")?,
    ///     Technique::Volumes { precision: Precision::F64, scheme: Scheme::Closed }
    /// );
    /// assert_eq!(Technique::parse("pcf")?, Technique::Pcf { size: 2048, radius: 2 });
    /// assert!(Technique::parse("jitter:0").is_err());
    /// # Ok::<(), shadow_volume::validate::TechniqueParseError>(())
    /// ```
    pub fn parse(text: &str) -> Result<Self, TechniqueParseError> {
        let fail = |why: &str| TechniqueParseError {
            given: text.into(),
            why: why.into(),
        };
        let (name, setting) = match text.split_once(':') {
            Some((n, s)) => (n, Some(s)),
            None => (text, None),
        };
        let size = |s: &str| -> Result<u32, TechniqueParseError> {
            s.parse::<u32>()
                .ok()
                .filter(|&n| (1..=MAX_MAP_SIZE).contains(&n))
                .ok_or_else(|| fail(&format!("the map size must be 1..={MAX_MAP_SIZE}")))
        };
        match name {
            "volumes" => {
                let (p, s) = setting
                    .unwrap_or("exact-auto")
                    .split_once('-')
                    .ok_or_else(|| fail("the setting is PRECISION-SCHEME, e.g. exact-closed"))?;
                let precision = p.parse::<Precision>().map_err(|e| fail(&e.to_string()))?;
                let scheme = s.parse::<Scheme>().map_err(|e| fail(&e.to_string()))?;
                Ok(Self::Volumes { precision, scheme })
            }
            "shadow-map" => {
                let s = setting.unwrap_or("2048");
                let (s, bias) = match s.strip_suffix("-nobias") {
                    Some(s) => (s, false),
                    None => (s, true),
                };
                Ok(Self::ShadowMap {
                    size: size(s)?,
                    bias,
                })
            }
            "projective" => Ok(Self::Projective {
                size: size(setting.unwrap_or("2048"))?,
            }),
            "id-map" => Ok(Self::IdMap {
                size: size(setting.unwrap_or("2048"))?,
            }),
            "jitter" => {
                let samples = setting
                    .unwrap_or("16")
                    .parse::<usize>()
                    .ok()
                    .filter(|&n| (1..=MAX_JITTER_SAMPLES).contains(&n))
                    .ok_or_else(|| fail(&format!("N must be 1..={MAX_JITTER_SAMPLES}")))?;
                Ok(Self::Jitter { samples })
            }
            "pcf" => {
                let (s, r) = setting
                    .unwrap_or("2048-2")
                    .split_once('-')
                    .ok_or_else(|| fail("the setting is SIZE-RADIUS, e.g. 2048-2"))?;
                let radius = r
                    .parse::<u32>()
                    .ok()
                    .filter(|r| (1..=crate::render::MAX_PCF_RADIUS).contains(r))
                    .ok_or_else(|| {
                        fail(&format!(
                            "the radius must be 1..={}",
                            crate::render::MAX_PCF_RADIUS
                        ))
                    })?;
                Ok(Self::Pcf {
                    size: size(s)?,
                    radius,
                })
            }
            _ => Err(fail("unknown technique")),
        }
    }

    /// The technique's name (`volumes`, `shadow-map`, `projective`,
    /// `id-map`, `jitter`, `pcf`).
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Volumes { .. } => "volumes",
            Self::ShadowMap { .. } => "shadow-map",
            Self::Projective { .. } => "projective",
            Self::IdMap { .. } => "id-map",
            Self::Jitter { .. } => "jitter",
            Self::Pcf { .. } => "pcf",
        }
    }

    /// The setting, as [`Technique::parse`] reads it back.
    ///
    /// ```
    /// use shadow_volume::validate::Technique;
    /// assert_eq!(Technique::Jitter { samples: 8 }.setting(), "8");
    /// ```
    #[must_use]
    pub fn setting(self) -> String {
        match self {
            Self::Volumes { precision, scheme } => {
                format!("{}-{}", precision.name(), scheme.name())
            }
            Self::ShadowMap { size, bias: true } => size.to_string(),
            Self::ShadowMap { size, bias: false } => format!("{size}-nobias"),
            Self::Projective { size } | Self::IdMap { size } => size.to_string(),
            Self::Jitter { samples } => samples.to_string(),
            Self::Pcf { size, radius } => format!("{size}-{radius}"),
        }
    }

    /// Soft techniques are measured by the lit-fraction error against the
    /// CPU fraction of an area light's samples, hard ones by mismatched
    /// pixels against the shadow truth.
    ///
    /// ```
    /// use shadow_volume::validate::Technique;
    /// assert!(Technique::Jitter { samples: 4 }.is_soft());
    /// assert!(!Technique::IdMap { size: 64 }.is_soft());
    /// ```
    #[must_use]
    pub fn is_soft(self) -> bool {
        matches!(self, Self::Jitter { .. } | Self::Pcf { .. })
    }

    /// Every technique at the settings of the chart (`--technique all`):
    /// volumes at every precision, closed and robust; shadow maps 512² …
    /// 8192² with and without bias; projective textures and id maps 512² …
    /// 4096²; jittered lights N = 1 … 64; PCF radius 1, 2, 4 at 2048² and
    /// 2 at 1024².
    ///
    /// ```
    /// use shadow_volume::validate::Technique;
    /// let all = Technique::chart();
    /// assert!(all.contains(&Technique::ShadowMap { size: 8192, bias: false }));
    /// assert_eq!(all.iter().filter(|t| t.name() == "jitter").count(), 7);
    /// ```
    #[must_use]
    pub fn chart() -> Vec<Self> {
        let mut all = Vec::new();
        for precision in [Precision::Fast, Precision::F64, Precision::Exact] {
            for scheme in [Scheme::Closed, Scheme::Robust] {
                all.push(Self::Volumes { precision, scheme });
            }
        }
        for size in [512, 1024, 2048, 4096, 8192] {
            for bias in [false, true] {
                all.push(Self::ShadowMap { size, bias });
            }
        }
        for size in [512, 1024, 2048, 4096] {
            all.push(Self::Projective { size });
        }
        for size in [512, 1024, 2048, 4096] {
            all.push(Self::IdMap { size });
        }
        for samples in [1, 2, 4, 8, 16, 32, 64] {
            all.push(Self::Jitter { samples });
        }
        for (size, radius) in [(2048, 1), (2048, 2), (2048, 4), (1024, 2)] {
            all.push(Self::Pcf { size, radius });
        }
        all
    }

    /// The `--technique list` text: one line per name.
    ///
    /// ```
    /// let text = shadow_volume::validate::Technique::list();
    /// assert!(text.lines().any(|l| l.starts_with("id-map")));
    /// ```
    #[must_use]
    pub fn list() -> String {
        let mut s = String::new();
        for (name, setting, what) in TECHNIQUE_NAMES {
            s.push_str(&format!("{:<28} {what}\n", format!("{name}:{setting}")));
        }
        s.push_str(&format!(
            "{:<28} every technique at the chart's settings\n",
            "all"
        ));
        s
    }
}

impl fmt::Display for Technique {
    /// `NAME:SETTING`, as [`Technique::parse`] reads it.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}", self.name(), self.setting())
    }
}

/// What measuring one technique on one scene found
/// ([`super::techniques::TechniqueRunner::run`]).
#[derive(Debug, Clone, PartialEq)]
pub struct TechniqueResult {
    /// The technique and setting.
    pub technique: Technique,
    /// What rendered and timed it.
    pub adapter: AdapterReport,
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Lights compared (hard techniques: every light of the scene; soft:
    /// one area light around the first point light).
    pub lights: usize,
    /// Surface pixels compared, summed over the lights.
    pub pixels: usize,
    /// Hard: surface pixels whose shadow disagrees with the CPU truth,
    /// summed over the lights. Soft: pixels whose lit fraction is off by
    /// more than [`SOFT_MISMATCH`].
    pub mismatched_pixels: usize,
    /// [`TechniqueResult::mismatched_pixels`] outside the truth's
    /// boundary band (soft: outside every reference sample's band).
    pub mismatched_outside_band: usize,
    /// Light-map techniques: the mismatches outside the band on receivers
    /// (surfaces that cast no shadow), where a projective texture is
    /// exact; `None` for volumes and soft techniques.
    pub receiver_mismatches_outside_band: Option<usize>,
    /// Soft: mean over surface pixels of |lit fraction − CPU fraction|.
    pub lit_fraction_error: Option<f64>,
    /// Soft: the largest per-pixel lit-fraction error.
    pub max_lit_fraction_error: Option<f64>,
    /// Soft: CPU reference samples of the area light.
    pub reference_samples: Option<usize>,
    /// Median wall time of one frame (all the technique's lights; for
    /// volumes and jittered lights including building the volumes on the
    /// CPU), upload and readback included, in milliseconds.
    pub ms_per_frame: f64,
    /// Of that, the median CPU time building volumes (0 for light maps).
    pub ms_volumes: f64,
    /// Where it is wrong, `width × height` RGBA8, top row first: hard
    /// techniques the first light — lit/shadowed grey where right,
    /// [`FALSE_SHADOW_COLOR`] / [`MISSED_SHADOW_COLOR`] where wrong (half
    /// as bright inside the band); soft techniques the per-pixel
    /// lit-fraction error as grey (white = 1).
    pub image: Vec<[u8; 4]>,
}

/// [`TechniqueResult::image`]: shadowed by the technique, lit by the truth.
pub const FALSE_SHADOW_COLOR: [u8; 4] = [255, 40, 40, 255];
/// [`TechniqueResult::image`]: lit by the technique, shadowed by the truth.
pub const MISSED_SHADOW_COLOR: [u8; 4] = [0, 220, 230, 255];

/// The lit-fraction error above which a soft pixel counts as mismatched.
pub const SOFT_MISMATCH: f64 = 0.1;

impl fmt::Display for TechniqueResult {
    /// One line: technique, time, mismatches (or the lit-fraction error).
    ///
    /// ```no_run
    /// use shadow_volume::render::Renderer;
    /// use shadow_volume::validate::{default_scene, Technique, TechniqueOptions, TechniqueRunner};
    /// let renderer = Renderer::new()?;
    /// let mut runner = TechniqueRunner::new(&renderer, &default_scene(), TechniqueOptions::DEFAULT)?;
    /// print!("{}", runner.run(Technique::parse("id-map:1024")?)?);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{:<12} {:<16} {:>9.2} ms  {:>7} mismatched ({:>7} outside the band) of {:>8} pixels",
            self.technique.name(),
            self.technique.setting(),
            self.ms_per_frame,
            self.mismatched_pixels,
            self.mismatched_outside_band,
            self.pixels
        )?;
        if let Some(r) = self.receiver_mismatches_outside_band {
            write!(f, ", {r} on receivers")?;
        }
        if let (Some(e), Some(m)) = (self.lit_fraction_error, self.max_lit_fraction_error) {
            write!(f, ", lit-fraction error mean {e:.5} max {m:.3}")?;
        }
        writeln!(f)
    }
}
