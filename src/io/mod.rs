//! Files in and out: OBJ and glTF/GLB loading (features `obj`, `gltf`;
//! untrusted input, typed errors, bounded work) and OBJ export with
//! `v x y z w` for vertices at infinity.

pub mod export;
#[cfg(any(feature = "obj", feature = "gltf"))]
pub mod load;
mod text;
