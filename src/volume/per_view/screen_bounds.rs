//! Where on screen, and at which depths, a light can reach and a caster's
//! volume can be: the rectangles an engine gives `set_scissor_rect` and
//! the depth bounds of APIs that have a depth-bounds test (Doom 3 and its
//! BFG edition scissor every light and bound every volume's depth; wgpu has
//! no depth-bounds test, so those are data here).
//!
//! Both are conservative: the projections of points that bound the region
//! — the corners of a box around a spot light's range; a caster's box and
//! its corners sent to infinity away from the light, whose convex hull
//! holds the volume — taken in `f64`, rounded outward by a pixel. Where one
//! of those points is not in front of the eye the projection is not a
//! bound and the answer is the whole screen (`None`).

use glam::{DMat4, DVec4, Mat4, Vec3};

use crate::light::Light;

/// Pixels from the top left, as `set_scissor_rect` takes them; empty
/// (`width` or `height` 0) when nothing of the region is on screen.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct ScreenRect {
    /// First column.
    pub x: u32,
    /// First row.
    pub y: u32,
    /// Columns.
    pub width: u32,
    /// Rows.
    pub height: u32,
}

impl ScreenRect {
    /// Whether pixel `(px, py)` is inside.
    #[must_use]
    pub fn contains(&self, px: u32, py: u32) -> bool {
        px >= self.x && py >= self.y && px - self.x < self.width && py - self.y < self.height
    }

    /// Whether nothing is inside.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.width == 0 || self.height == 0
    }
}

/// What a region covers on screen: its pixels and its depths (`z / w` of
/// the view-projection the bounds were taken with; with reverse-Z the far
/// end is the smaller).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScreenBounds {
    /// The pixels.
    pub rect: ScreenRect,
    /// The smallest and largest depth.
    pub depth: (f32, f32),
}

/// The screen a spot light with a finite range can reach: the projection
/// of the box around its range's sphere. `None` — the whole screen — for
/// every other light, and where that box is not in front of the eye.
///
/// ```
/// use glam::{Mat4, Vec3};
/// use shadow_volume::{Light, volume::light_bounds};
/// let view_proj = Mat4::perspective_infinite_reverse_rh(1.0, 1.0, 0.1)
///     * Mat4::look_at_rh(Vec3::new(0.0, -20.0, 5.0), Vec3::ZERO, Vec3::Z);
/// let spot = Light::spot(Vec3::new(3.0, 0.0, 2.0), Vec3::NEG_Z, 0.4)?.with_range(2.5)?;
/// let b = light_bounds(&spot, view_proj, 640, 640).unwrap();
/// assert!(b.rect.width < 200 && b.rect.x > 320); // a small rectangle right of centre
/// assert!(light_bounds(&Light::point(Vec3::ZERO)?, view_proj, 640, 640).is_none());
/// # Ok::<(), shadow_volume::LightError>(())
/// ```
#[must_use]
pub fn light_bounds(
    light: &Light,
    view_proj: Mat4,
    width: u32,
    height: u32,
) -> Option<ScreenBounds> {
    let cone = light.cone()?;
    let r = f64::from(cone.range());
    if !r.is_finite() {
        return None;
    }
    let c = light.homogeneous().truncate().as_dvec3();
    let corners: Vec<DVec4> = (0..8)
        .map(|i| {
            let s = |bit: usize| if i & bit != 0 { r } else { -r };
            (c + glam::DVec3::new(s(1), s(2), s(4))).extend(1.0)
        })
        .collect();
    project(&corners, view_proj.as_dmat4(), width, height)
}

/// The screen and depths `light`'s volume of a caster with bounds
/// `(min, max)` can cover: the projection of the box and of its corners
/// sent to infinity away from the light. `None` — the whole screen — where
/// a point of that hull is not in front of the eye (the eye in or behind
/// the volume's reach); an empty rectangle where the volume is off
/// screen.
///
/// ```
/// use glam::{Mat4, Vec3};
/// use shadow_volume::{Light, volume::volume_bounds};
/// let view_proj = Mat4::perspective_infinite_reverse_rh(1.0, 1.0, 0.1)
///     * Mat4::look_at_rh(Vec3::new(0.0, -20.0, 5.0), Vec3::ZERO, Vec3::Z);
/// let sun = Light::directional(Vec3::new(0.0, 0.0, 1.0))?;
/// let b = volume_bounds((Vec3::splat(-0.5), Vec3::splat(0.5)), &sun, view_proj, 640, 640).unwrap();
/// assert!(b.rect.width < 100); // a column below the box
/// assert_eq!(b.depth.0, 0.0); // it reaches infinity (reverse-Z)
/// # Ok::<(), shadow_volume::LightError>(())
/// ```
#[must_use]
pub fn volume_bounds(
    bounds: (Vec3, Vec3),
    light: &Light,
    view_proj: Mat4,
    width: u32,
    height: u32,
) -> Option<ScreenBounds> {
    let (lo, hi) = (bounds.0.as_dvec3(), bounds.1.as_dvec3());
    if !(lo.is_finite() && hi.is_finite()) {
        return None;
    }
    let l = light.homogeneous().as_dvec4();
    let mut points = Vec::with_capacity(16);
    for i in 0..8 {
        let p = glam::DVec3::new(
            if i & 1 != 0 { hi.x } else { lo.x },
            if i & 2 != 0 { hi.y } else { lo.y },
            if i & 4 != 0 { hi.z } else { lo.z },
        );
        points.push(p.extend(1.0));
        // the corner sent to infinity away from the light
        let away = if light.is_point() {
            p - l.truncate()
        } else {
            -l.truncate()
        };
        if away != glam::DVec3::ZERO {
            points.push(away.extend(0.0));
        }
    }
    project(&points, view_proj.as_dmat4(), width, height)
}

/// The pixel rectangle and depth range of the convex hull of homogeneous
/// `points`, or `None` when one is not in front of the eye.
fn project(points: &[DVec4], view_proj: DMat4, width: u32, height: u32) -> Option<ScreenBounds> {
    let (mut x0, mut y0, mut x1, mut y1) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
    let (mut d0, mut d1) = (f64::MAX, f64::MIN);
    for &p in points {
        let clip = view_proj * p;
        // not in front of the eye: the projection bounds nothing
        let least = 1e-12 * clip.truncate().abs().max_element().max(1.0);
        if clip.w.is_nan() || clip.w <= least {
            return None;
        }
        let (x, y, z) = (clip.x / clip.w, clip.y / clip.w, clip.z / clip.w);
        let (px, py) = (
            (x + 1.0) * 0.5 * f64::from(width),
            (1.0 - y) * 0.5 * f64::from(height),
        );
        (x0, y0, x1, y1) = (x0.min(px), y0.min(py), x1.max(px), y1.max(py));
        (d0, d1) = (d0.min(z), d1.max(z));
    }
    let clamp = |v: f64, n: u32| v.clamp(0.0, f64::from(n)) as u32;
    // a pixel of margin either side: rasterisation rounds, the bound must not
    let (ax, ay) = (
        clamp(x0.floor() - 1.0, width),
        clamp(y0.floor() - 1.0, height),
    );
    let (bx, by) = (
        clamp(x1.ceil() + 1.0, width),
        clamp(y1.ceil() + 1.0, height),
    );
    let margin = 1e-6 * d1.abs().max(1e-30);
    Some(ScreenBounds {
        rect: ScreenRect {
            x: ax,
            y: ay,
            width: bx - ax,
            height: by - ay,
        },
        depth: (
            ((d0 - margin).max(0.0) as f32).min(d0 as f32),
            ((d1 + margin) as f32).max(d1 as f32),
        ),
    })
}
