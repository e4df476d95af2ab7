//! The crate's own headless renderer (feature `render`): a frame drawn
//! the way a game would — depth, volumes into the stencil, lighting, and
//! beside them the shadow-map baseline — with the stencil counts read
//! back for the validator.

pub(crate) mod device;
pub(crate) mod encode;
pub(crate) mod frame;
pub(crate) mod gpu_frame;
pub(crate) mod image;
pub(crate) mod passes;
pub(crate) mod pipelines;
pub(crate) mod readback;
pub(crate) mod shadow_map;
