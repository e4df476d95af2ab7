//! How big the compute path's buffers are: the parameter and counter
//! layouts, the output regions' capacity, the counts read back.

use crate::render::error::RenderError;

/// Bytes of the compute parameters (group 0 binding 0).
pub const COMPUTE_PARAMS_SIZE: u64 = 96;

/// Bytes of the counters (group 0 binding 4): four `DrawIndirectArgs`
/// (sides, light cap, reversed light cap, dark cap; 16 bytes each), the
/// vertices each region asked for, a status word.
pub const COMPUTE_COUNTERS_SIZE: u64 = 96;

/// Status bit: a region asked for more than its capacity.
pub(super) const STATUS_OVERFLOW: u32 = 1;
/// Status bit: a point light coincides with a vertex it extrudes.
pub(super) const STATUS_LIGHT_AT_VERTEX: u32 = 2;
/// How many triangles each output region of [`ComputeVolumes`](crate::render::ComputeVolumes) holds.
///
/// ```
/// use shadow_volume::render::ComputeCapacity;
/// let c = ComputeCapacity::worst_case(100);
/// assert_eq!((c.side_triangles, c.light_cap_triangles), (600, 100));
/// assert_eq!(c.bytes(), (600 + 300) * 3 * 16);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct ComputeCapacity {
    /// Side triangles (two a quad; one for a directional light).
    pub side_triangles: u32,
    /// Light-cap triangles kept in their order.
    pub light_cap_triangles: u32,
    /// Light-cap triangles of faces behind the light (robust scheme),
    /// drawn with the opposite front face.
    pub reversed_light_cap_triangles: u32,
    /// Dark-cap triangles (point lights).
    pub dark_cap_triangles: u32,
}

impl ComputeCapacity {
    /// The bound nothing exceeds for a caster of `faces` faces: `6F` side
    /// triangles (an edge's multiplicity is at most the number of faces on
    /// it, and those number `3F` over all edges), `F` in each cap.
    /// Saturates at `u32::MAX` (then [`ComputeVolumes::new`](crate::render::ComputeVolumes::new) refuses it).
    ///
    /// See [`ComputeCapacity`] for an example.
    #[must_use]
    pub fn worst_case(faces: usize) -> Self {
        let f = u32::try_from(faces).unwrap_or(u32::MAX);
        Self {
            side_triangles: f.saturating_mul(6),
            light_cap_triangles: f,
            reversed_light_cap_triangles: f,
            dark_cap_triangles: f,
        }
    }

    /// Triangles per region: sides, light cap, reversed light cap, dark cap.
    #[must_use]
    pub(super) fn regions(&self) -> [u32; 4] {
        [
            self.side_triangles,
            self.light_cap_triangles,
            self.reversed_light_cap_triangles,
            self.dark_cap_triangles,
        ]
    }

    /// Bytes of the output vertex buffer (16 a vertex, 3 a triangle).
    ///
    /// See [`ComputeCapacity`] for an example.
    #[must_use]
    pub fn bytes(&self) -> u64 {
        self.regions().iter().map(|&t| u64::from(t) * 48).sum()
    }
}

/// What one light's dispatch produced, read back
/// ([`ComputeVolumes::read_counts`](crate::render::ComputeVolumes::read_counts)): the triangles each region asked for
/// (more than its capacity on overflow) and the status.
///
/// ```
/// use shadow_volume::render::{ComputeCapacity, ComputeCounts, RenderError};
/// let c = ComputeCounts { side_triangles: 700, light_cap_triangles: 0, reversed_light_cap_triangles: 0,
///     dark_cap_triangles: 0, overflow: true, light_at_vertex: false };
/// let e = c.check(&ComputeCapacity::worst_case(100)).unwrap_err();
/// assert!(matches!(e, RenderError::ComputeOverflow { requested: 700, capacity: 600, .. }));
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct ComputeCounts {
    /// Side triangles asked for.
    pub side_triangles: u32,
    /// Light-cap triangles asked for.
    pub light_cap_triangles: u32,
    /// Reversed light-cap triangles asked for.
    pub reversed_light_cap_triangles: u32,
    /// Dark-cap triangles asked for.
    pub dark_cap_triangles: u32,
    /// Some region did not fit: nothing was drawn.
    pub overflow: bool,
    /// A point light lies on a vertex it extrudes (the CPU build fails
    /// with `VolumeError::LightAtVertex`): nothing was drawn.
    pub light_at_vertex: bool,
}

impl ComputeCounts {
    pub(super) fn regions(&self) -> [u32; 4] {
        [
            self.side_triangles,
            self.light_cap_triangles,
            self.reversed_light_cap_triangles,
            self.dark_cap_triangles,
        ]
    }

    /// `Ok` when the volume was drawn whole.
    ///
    /// # Errors
    ///
    /// [`RenderError::ComputeOverflow`] naming the first region over
    /// `capacity`; [`RenderError::InvalidFrame`] when the light lies on a
    /// vertex.
    ///
    /// See [`ComputeCounts`] for an example.
    pub fn check(&self, capacity: &ComputeCapacity) -> Result<(), RenderError> {
        const NAMES: [&str; 4] = ["sides", "light cap", "reversed light cap", "dark cap"];
        let over = self
            .regions()
            .into_iter()
            .zip(capacity.regions())
            .zip(NAMES);
        for ((requested, capacity), part) in over {
            if requested > capacity {
                return Err(RenderError::ComputeOverflow {
                    part,
                    requested,
                    capacity,
                });
            }
        }
        if self.overflow {
            return Err(RenderError::ComputeOverflow {
                part: "some region",
                requested: 0,
                capacity: 0,
            });
        }
        if self.light_at_vertex {
            return Err(RenderError::LightOnVertex);
        }
        Ok(())
    }
}
