//! The boundary band: the pixels where rasterisation and ray casting may
//! legitimately disagree, found by sampling each pixel's centre and its
//! four corners (docs/truth.md has the five rules), and the
//! per-pixel truths assembled from those samples.

use std::sync::atomic::{AtomicUsize, Ordering};

use crate::mesh::NO_INDEX;

use super::{GroundTruth, LightTruth, Shadow};

/// Samples on a grid (pixel centres or corners): per sample the hit
/// object, and per sample and light the count, the flags and (centres
/// only) the independent count.
pub(crate) struct Grid {
    cols: usize,
    lights: usize,
    object: Vec<u32>,
    count: Vec<i32>,
    flags: Vec<u8>,
    model: Vec<i32>,
}

pub(crate) const F_SHADOW: u8 = 1;
pub(crate) const F_SURFACE: u8 = 2;
pub(crate) const F_DEGENERATE: u8 = 4;
/// The visible point is outside the light's cone or range.
pub(crate) const F_UNLIT: u8 = 8;

impl Grid {
    fn at(&self, x: usize, y: usize, l: usize) -> (u32, i32, u8) {
        let s = y * self.cols + x;
        let k = s * self.lights + l;
        (self.object[s], self.count[k], self.flags[k])
    }

    fn model(&self, x: usize, y: usize, l: usize) -> i32 {
        self.model[(y * self.cols + x) * self.lights + l]
    }
}

/// Rows of samples done, reported as they finish.
struct Counter<'a> {
    done: AtomicUsize,
    total: usize,
    progress: &'a (dyn Fn(usize, usize) + Sync),
}

impl Counter<'_> {
    fn add_one(&self) {
        let done = self.done.fetch_add(1, Ordering::Relaxed) + 1;
        (self.progress)(done, self.total);
    }
}

impl GroundTruth {
    /// Samples `rows × cols` points at `(x + offset, y + offset)`, the rows
    /// shared among threads.
    fn grid(
        &self,
        cols: usize,
        rows: usize,
        offset: f64,
        unclipped: bool,
        rows_done: &Counter<'_>,
    ) -> Grid {
        let nl = self.lights.len();
        // the snapping rule and the independent count at pixel centres only
        let centre = offset == 0.5;
        let mut object = vec![NO_INDEX; cols * rows];
        let mut count = vec![0i32; cols * rows * nl];
        let mut flags = vec![0u8; cols * rows * nl];
        let mut model = vec![0i32; cols * rows * nl];
        let threads = std::thread::available_parallelism()
            .map_or(1, |n| n.get())
            .clamp(1, 32);
        let rows_per = rows.div_ceil(threads).max(1);
        std::thread::scope(|scope| {
            let chunks = object
                .chunks_mut(rows_per * cols)
                .zip(count.chunks_mut((rows_per * cols * nl).max(1)))
                .zip(flags.chunks_mut((rows_per * cols * nl).max(1)))
                .zip(model.chunks_mut((rows_per * cols * nl).max(1)))
                .enumerate();
            for (chunk, (((object, count), flags), model)) in chunks {
                scope.spawn(move || {
                    let mut slots = vec![(0i32, 0u8, 0i32); nl];
                    let mut scratch = Vec::new();
                    for (i, obj) in object.iter_mut().enumerate() {
                        let y = chunk * rows_per + i / cols;
                        let x = i % cols;
                        *obj = self.sample(
                            x as f64 + offset,
                            y as f64 + offset,
                            unclipped,
                            centre,
                            &mut scratch,
                            &mut slots,
                        );
                        for (l, &(c, f, m)) in slots.iter().enumerate() {
                            let k = i * nl + l;
                            if let (Some(cs), Some(fs), Some(ms)) =
                                (count.get_mut(k), flags.get_mut(k), model.get_mut(k))
                            {
                                *cs = c;
                                *fs = f;
                                *ms = m;
                            }
                        }
                        if x + 1 == cols {
                            rows_done.add_one();
                        }
                    }
                });
            }
        });
        Grid {
            cols,
            lights: nl,
            object,
            count,
            flags,
            model,
        }
    }

    /// Per light: expected counts, shadow truth and the boundary band, for
    /// a rasteriser with (`unclipped = true`) or without depth clamping.
    /// The pixel rows are shared among threads.
    ///
    /// ```
    /// use glam::Vec3;
    /// use shadow_volume::truth::{GroundTruth, Shadow, TruthView};
    /// use shadow_volume::{mesh::shapes, Light};
    /// let floor = shapes::grid(Vec3::new(-4.0, -4.0, 0.0), Vec3::X * 8.0, Vec3::Y * 8.0, 1, 1);
    /// let view = TruthView::look_at(Vec3::new(0.0, -0.01, 9.0), Vec3::ZERO, Vec3::Z, 1.0, 0.1, 32, 32);
    /// let light = Light::point(Vec3::new(0.0, 0.0, 5.0))?;
    /// // no caster: nothing in shadow, nothing counted
    /// let truth = GroundTruth::new(view, &floor.positions().iter().map(|p| p.to_array()).collect::<Vec<_>>(),
    ///     &floor.triangles().iter().flatten().copied().collect::<Vec<_>>(), &[0, 0], &[false], &[(light, vec![])])?;
    /// let t = &truth.compute(true)[0];
    /// assert!(t.shadow.iter().all(|&s| s != Shadow::Shadowed));
    /// assert!(t.shadow.iter().filter(|&&s| s == Shadow::Lit).count() > 500);
    /// assert!(t.expected.iter().all(|&c| c == 0));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn compute(&self, unclipped: bool) -> Vec<LightTruth> {
        self.compute_with_progress(unclipped, &|_, _| {})
    }

    /// [`GroundTruth::compute`], calling `progress(rows_done, rows)` (from
    /// the worker threads) as rows of samples are done — pixel centres
    /// and corners, `2·height + 1` rows in all.
    ///
    /// ```
    /// use glam::Vec3;
    /// use std::sync::atomic::{AtomicUsize, Ordering};
    /// use shadow_volume::truth::{GroundTruth, TruthView};
    /// let view = TruthView::look_at(Vec3::Z, Vec3::ZERO, Vec3::Y, 1.0, 0.1, 8, 4);
    /// let light = shadow_volume::Light::directional(Vec3::Z)?;
    /// let truth = GroundTruth::new(view, &[], &[], &[], &[], &[(light, vec![])])?;
    /// let last = AtomicUsize::new(0);
    /// truth.compute_with_progress(true, &|done, total| {
    ///     assert_eq!(total, 9);
    ///     last.fetch_max(done, Ordering::Relaxed);
    /// });
    /// assert_eq!(last.into_inner(), 9);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn compute_with_progress(
        &self,
        unclipped: bool,
        progress: &(dyn Fn(usize, usize) + Sync),
    ) -> Vec<LightTruth> {
        let (w, h) = (self.width, self.height);
        if self.lights.is_empty() {
            progress(2 * h + 1, 2 * h + 1);
            return Vec::new();
        }
        let rows_done = Counter {
            done: AtomicUsize::new(0),
            total: 2 * h + 1,
            progress,
        };
        let centres = self.grid(w, h, 0.5, unclipped, &rows_done);
        let corners = self.grid(w + 1, h + 1, 0.0, unclipped, &rows_done);
        (0..self.lights.len())
            .map(|l| {
                let mut t = LightTruth {
                    expected: Vec::with_capacity(w * h),
                    shadow: Vec::with_capacity(w * h),
                    band: Vec::with_capacity(w * h),
                    model: Vec::new(),
                };
                let with_model = self.lights[l].model.is_some() && self.model.is_some();
                for y in 0..h {
                    for x in 0..w {
                        let (obj, count, flags) = centres.at(x, y, l);
                        let surface = flags & F_SURFACE != 0;
                        t.expected.push(count);
                        if with_model {
                            t.model.push(centres.model(x, y, l));
                        }
                        t.shadow.push(match (surface, flags & F_SHADOW != 0) {
                            (false, _) => Shadow::NoSurface,
                            _ if flags & F_UNLIT != 0 => Shadow::Unlit,
                            (true, true) => Shadow::Shadowed,
                            (true, false) => Shadow::Lit,
                        });
                        let mut band = flags & F_DEGENERATE != 0;
                        for (cx, cy) in [(x, y), (x + 1, y), (x, y + 1), (x + 1, y + 1)] {
                            let (o, c, f) = corners.at(cx, cy, l);
                            band |= o != obj
                                || c != count
                                || f & F_DEGENERATE != 0
                                || (f & (F_SHADOW | F_SURFACE)) != (flags & (F_SHADOW | F_SURFACE));
                        }
                        t.band.push(band);
                    }
                }
                t
            })
            .collect()
    }
}
