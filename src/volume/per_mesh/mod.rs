//! Per mesh: what a [`Caster`](crate::Caster) computes once and refits per
//! pose — its faces in cluster order, their planes, the clusters' bounds
//! and the faces beside each edge. Nothing here depends on a light.

pub(crate) mod caster;
pub(crate) mod cluster_order;
pub(crate) mod clusters;
pub(crate) mod fans;
pub(crate) mod planes;
