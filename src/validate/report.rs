//! The result tables, as the CLI prints them and tests show them on
//! failure: `Display` for [`Validation`] and [`SoftValidation`].

use std::fmt;

use super::{SoftValidation, Validation};

impl fmt::Display for Validation {
    /// The adapter, the image size, one row per light (method, shadowed
    /// pixels, mismatches, band, mismatches outside the band) with a line
    /// per caster, and the shadow-map baseline when it ran.
    ///
    /// ```no_run
    /// use shadow_volume::render::Renderer;
    /// use shadow_volume::validate::{default_scene, validate, ValidateOptions};
    /// let v = validate(&Renderer::new()?, &default_scene(), &ValidateOptions::DEFAULT)?;
    /// print!("{v}");
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "adapter: {}", self.adapter)?;
        writeln!(f, "image: {}x{}", self.width, self.height)?;
        if self.path != crate::render::VolumePath::Cpu {
            writeln!(f, "volumes built by: {}", self.path.name())?;
        }
        let names: Vec<String> = self
            .lights
            .iter()
            .map(|l| {
                format!(
                    "({}, {}, {}, {})",
                    l.light.x, l.light.y, l.light.z, l.light.w
                )
            })
            .collect();
        // columns as wide as the longest light and caster name
        let w = names
            .iter()
            .map(|n| n.chars().count())
            .max()
            .unwrap_or(0)
            .max(28);
        let cw = self
            .lights
            .iter()
            .flat_map(|l| &l.casters)
            .map(|c| c.name.chars().count())
            .max()
            .unwrap_or(0)
            .max(24);
        writeln!(
            f,
            "  {:<w$} {:>8} {:>9} {:>10} {:>10} {:>9} {:>10} {:>6}  result",
            "light",
            "method",
            "shadowed",
            "count_mis",
            "shadow_mis",
            "boundary",
            "outside",
            "model"
        )?;
        for (l, name) in self.lights.iter().zip(&names) {
            writeln!(
                f,
                "  {:<w$} {:>8} {:>9} {:>10} {:>10} {:>9} {:>4}/{:<5} {:>6}  {}",
                name,
                l.method,
                l.shadowed_pixels,
                l.count_mismatches,
                l.shadow_mismatches,
                l.boundary_pixels,
                l.count_mismatches_outside_band,
                l.shadow_mismatches_outside_band,
                l.model_count_mismatches_outside_band,
                if l.is_clean() { "passed" } else { "FAILED" }
            )?;
            for c in &l.casters {
                writeln!(
                    f,
                    "      {:<cw$} {:>6} {:>8} triangles, {} saved",
                    c.name,
                    c.method.name(),
                    c.triangles,
                    c.triangles_saved
                )?;
            }
        }
        writeln!(
            f,
            "  count_mis: pixels whose stencil is not the count the drawn volumes give (the renderer is wrong);\n  \
             shadow_mis: surface pixels whose stencil (zero or not) disagrees with the ray-traced shadow (the\n  \
             volumes or the method are wrong: z-pass seen from inside a shadow has few of the first, many of\n  \
             these); outside = count/shadow mismatches outside the boundary band, where a pixel's samples all\n  \
             agree; model = pixels outside it where the volumes' count is not the independent count from the\n  \
             faces and the light (reported beside the verdict). A light passes with 0/0 outside."
        )?;
        let bad = self.mismatches_outside_band();
        if self.is_clean() {
            writeln!(
                f,
                "result: passed (no mismatch outside the band for any light)"
            )?;
        } else {
            writeln!(
                f,
                "result: FAILED ({bad} mismatches outside the band, in {} of {} lights)",
                self.lights.iter().filter(|l| !l.is_clean()).count(),
                self.lights.len()
            )?;
        }
        if let Some(p) = self.shadow_map {
            writeln!(
                f,
                "shadow map {0}x{0} (bias constant {1}, slope scale {2}, clamp {3}):",
                p.size, p.constant, p.slope_scale, p.clamp
            )?;
            for l in &self.lights {
                writeln!(
                    f,
                    "  ({}, {}, {}, {}): shadowed {}, shadow-map mismatches {} ({} outside the band)",
                    l.light.x,
                    l.light.y,
                    l.light.z,
                    l.light.w,
                    l.shadowed_pixels,
                    l.shadow_map_mismatches.unwrap_or(0),
                    l.shadow_map_mismatches_outside_band.unwrap_or(0)
                )?;
            }
        }
        Ok(())
    }
}

impl fmt::Display for SoftValidation {
    /// One line: samples, radius, penumbra pixels, the lit-fraction error
    /// (mean, max; and outside the band).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "soft shadows: {} samples, radius {}: {} penumbra pixels, lit-fraction error mean {:.5} max {:.3} (outside the band: mean {:.5}, max {:.3})",
            self.samples,
            self.radius,
            self.penumbra_pixels,
            self.mean_error,
            self.max_error,
            self.mean_error_outside_band,
            self.max_error_outside_band
        )
    }
}
