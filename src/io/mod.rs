//! Files in and out: OBJ and glTF/GLB loading (features `obj`, `gltf`;
//! untrusted input, typed errors, bounded work) and OBJ export with
//! `v x y z w` for vertices at infinity; [`replace_file`], how every
//! output is written (beside, then renamed: no half files, links replaced).

pub mod export;
#[cfg(any(feature = "obj", feature = "gltf"))]
pub mod load;
mod replace;
mod text;

pub use self::replace::replace_file;
