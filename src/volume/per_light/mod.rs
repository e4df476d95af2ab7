//! Per light: the stages [`VolumeBuilder`](crate::VolumeBuilder) runs in
//! order for one caster and one light — facing (per face, or per cluster
//! first), silhouette, `w = 0` extrusion, caps — into a sink. Each stage
//! owns its two-core form (`crate::split`); none reads a camera.

pub(crate) mod builder;
pub(crate) mod caps;
pub(crate) mod cluster_facing;
pub(crate) mod extrude;
pub(crate) mod facing;
pub(crate) mod silhouette;
pub(crate) mod sink;
