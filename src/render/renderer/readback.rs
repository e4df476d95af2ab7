//! Getting the images back: where each sits in the one `MAP_READ` buffer
//! ([`ReadbackLayout`]), mapping it ([`Renderer::map_and_read`], the wgpu
//! examples' headless pattern), and unpacking it into a [`FrameOutput`].

use std::sync::mpsc;

use crate::render::error::RenderError;
use crate::render::gpu_common::{GPU_TIMEOUT, MAX_EXTRA_POLLS};
use crate::render::renderer::device::Renderer;
use crate::render::renderer::frame::FrameOutput;

/// Where the images sit in the one readback buffer: colour first, then one
/// stencil image per light, then one shadow-map image per light (only where
/// some light has one), rows padded to 256 bytes.
pub(in crate::render) struct ReadbackLayout {
    width: u32,
    height: u32,
    lights: usize,
    /// Bytes per padded row of the colour image.
    pub color_row: u32,
    /// Bytes per padded row of a stencil or shadow-map image.
    pub stencil_row: u32,
    /// The buffer's size in bytes.
    pub total: u64,
}

impl ReadbackLayout {
    /// The layout of `lights` stencil images and, where any of `maps` is
    /// set, as many shadow-map images.
    pub(in crate::render) fn new(
        width: u32,
        height: u32,
        lights: usize,
        maps: &[bool],
    ) -> Result<Self, RenderError> {
        let align = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let pad = |bytes: u64| {
            u32::try_from(bytes.div_ceil(u64::from(align)) * u64::from(align)).map_err(|_| {
                RenderError::ExceedsLimit(format!("a {width}-pixel row is too long to copy"))
            })
        };
        let color_row = pad(u64::from(width) * 4)?;
        let stencil_row = pad(u64::from(width))?;
        let images = if maps.contains(&true) {
            2 * lights as u64
        } else {
            lights as u64
        };
        let total = u64::from(height)
            .checked_mul(u64::from(color_row) + images * u64::from(stencil_row))
            .ok_or_else(|| {
                RenderError::ExceedsLimit(format!(
                    "{width}×{height} images for {lights} lights overflow a buffer size"
                ))
            })?;
        Ok(Self {
            width,
            height,
            lights,
            color_row,
            stencil_row,
            total,
        })
    }

    /// Where light `light`'s stencil image starts.
    pub(in crate::render) fn stencil_offset(&self, light: usize) -> u64 {
        u64::from(self.color_row) * u64::from(self.height)
            + light as u64 * u64::from(self.stencil_row) * u64::from(self.height)
    }

    /// Where light `light`'s shadow-map image starts.
    pub(in crate::render) fn shadow_map_offset(&self, light: usize) -> u64 {
        self.stencil_offset(self.lights + light)
    }

    /// The images without their row padding.
    pub(in crate::render) fn unpack(
        &self,
        bytes: &[u8],
        lights: usize,
        maps: &[bool],
    ) -> FrameOutput {
        let (w, h) = (self.width as usize, self.height as usize);
        let rows = |offset: u64, row: u32, bpp: usize| {
            let (offset, row) = (offset as usize, row as usize);
            (0..h)
                .flat_map(move |y| {
                    let start = offset + y * row;
                    bytes.get(start..start + w * bpp).unwrap_or(&[])
                })
                .copied()
        };
        let color_bytes: Vec<u8> = rows(0, self.color_row, 4).collect();
        let color = color_bytes
            .chunks_exact(4)
            .map(|c| [c[0], c[1], c[2], c[3]])
            .collect();
        let stencil = (0..lights)
            .map(|l| rows(self.stencil_offset(l), self.stencil_row, 1).collect())
            .collect();
        let shadow_maps = (0..lights)
            .map(|l| {
                maps.get(l).copied().unwrap_or(false).then(|| {
                    rows(self.shadow_map_offset(l), self.stencil_row, 1)
                        .map(|v| u8::from(v >= 128))
                        .collect()
                })
            })
            .collect();
        FrameOutput {
            width: self.width,
            height: self.height,
            stencil,
            color,
            shadow_maps,
        }
    }
}

impl Renderer {
    /// Maps `buffer` once `submission` is done and copies it out: polls
    /// until the map callback has run, failing on a lost device, a timeout
    /// ([`GPU_TIMEOUT`]) or too many idle polls ([`MAX_EXTRA_POLLS`]).
    pub(in crate::render) fn map_and_read(
        &self,
        buffer: &wgpu::Buffer,
        submission: wgpu::SubmissionIndex,
    ) -> Result<Vec<u8>, RenderError> {
        let (sender, receiver) = mpsc::channel();
        buffer.map_async(wgpu::MapMode::Read, .., move |result| {
            // The receiver outlives the poll below; nothing to do if not.
            let _ = sender.send(result);
        });
        let mut submission = Some(submission);
        let mut polls = 0;
        let result = loop {
            self.device
                .poll(wgpu::PollType::Wait {
                    submission_index: submission.take(),
                    timeout: Some(GPU_TIMEOUT),
                })
                .map_err(|e| RenderError::Readback(format!("waiting for the GPU: {e}")))?;
            match receiver.try_recv() {
                Ok(result) => break result,
                Err(mpsc::TryRecvError::Empty) => {
                    // The callback runs on a later poll; a lost device never
                    // calls it.
                    self.check_lost()?;
                    polls += 1;
                    if polls > MAX_EXTRA_POLLS {
                        return Err(RenderError::Readback(format!(
                            "the buffer was not mapped after {polls} waits for an idle GPU"
                        )));
                    }
                    std::thread::yield_now();
                }
                Err(mpsc::TryRecvError::Disconnected) => {
                    return Err(RenderError::Readback(
                        "the map callback was dropped without an answer".into(),
                    ))
                }
            }
        };
        result.map_err(|e| RenderError::Readback(format!("mapping the readback buffer: {e}")))?;
        let bytes = buffer
            .get_mapped_range(..)
            .map_err(|e| RenderError::Readback(format!("reading the mapped buffer: {e}")))?
            .to_vec();
        buffer.unmap();
        Ok(bytes)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn readback_layout_pads_rows() {
        let layout = ReadbackLayout::new(3, 2, 2, &[false, false]).unwrap();
        assert_eq!((layout.color_row, layout.stencil_row), (256, 256));
        assert_eq!(layout.total, 256 * 2 * 3);
        let mut bytes = vec![0u8; layout.total as usize];
        bytes[layout.stencil_offset(1) as usize + 256 + 2] = 7; // light 1, (2, 1)
        bytes[4] = 9; // colour (1, 0).r
        let out = layout.unpack(&bytes, 2, &[false, false]);
        assert_eq!(out.stencil_at(1, 2, 1), Some(7));
        assert_eq!(out.stencil[0], vec![0; 6]);
        assert_eq!(out.color_at(1, 0), Some([9, 0, 0, 0]));
    }
}
