//! Per view: what a camera decides for each caster's volume — no volume,
//! z-pass or z-fail ([`Method`](crate::Method)) — and the light caps'
//! depth bias. Culling, scissoring or clamping volumes to a view goes here.
//!
//! | file | what |
//! |---|---|
//! | `camera.rs` | [`Camera`](crate::volume::Camera): frustum planes and the near rectangle |
//! | `method.rs` | the choice per caster (separating axes, McGuire et al. 2003); what each method draws |
//! | `for_view.rs` | [`build_for_view`](crate::volume::build_for_view): choose, then build only that |
//! | `cap_bias.rs` | the light caps' depth bias ([`cap_depth`](crate::volume::cap_depth)) |
//! | `clamp.rs` | volumes cut at a plane beyond their receivers (CC shadow volumes, Lloyd et al. 2004: [`clamp_plane`](crate::volume::clamp_plane), [`clamp_volume`](crate::volume::clamp_volume)) |
//! | `fill.rs` | the fragments a volume rasterises ([`volume_fragments`](crate::volume::volume_fragments)) |
//! | `screen_bounds.rs` | the pixels and depths a light can reach and a volume can cover ([`light_bounds`](crate::volume::light_bounds), [`volume_bounds`](crate::volume::volume_bounds)): scissor rectangles and depth bounds |

pub(crate) mod camera;
pub(crate) mod cap_bias;
pub(crate) mod clamp;
pub(crate) mod fill;
pub(crate) mod for_view;
pub(crate) mod method;
pub(crate) mod screen_bounds;
