//! What a loader gives back ([`LoadedScene`], one [`LoadedObject`] per
//! object or instance) and the bounds it is read under ([`LoadLimits`]).

use super::error::LoadError;
use crate::mesh::Mesh;

/// One OBJ object/group, or one glTF mesh instance (a node with a mesh), in
/// world space.
///
/// ```
/// use shadow_volume::io::load::{load_obj_from_bytes, LoadError};
/// let scene = load_obj_from_bytes(b"o tri\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")?;
/// assert_eq!(scene.objects[0].name, "tri");
/// assert_eq!(scene.objects[0].mesh.triangles().len(), 1);
/// # Ok::<(), LoadError>(())
/// ```
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LoadedObject {
    /// The OBJ object/group name, or the glTF node name (falling back to the
    /// mesh name, then to `"node N"`).
    pub name: String,
    /// The object's triangles, with their own compact vertex array.
    pub mesh: Mesh,
}

/// Everything a loader read from one file.
///
/// ```
/// use shadow_volume::io::load::{load_obj_from_bytes, LoadError};
/// let scene = load_obj_from_bytes(b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nl 1 2\n")?;
/// assert_eq!(scene.mesh.triangles().len(), 1);
/// assert_eq!((scene.primitives, scene.skipped_primitives), (2, 1));
/// # Ok::<(), LoadError>(())
/// ```
#[derive(Debug, Clone, Default, PartialEq)]
#[non_exhaustive]
pub struct LoadedScene {
    /// All triangles of the file merged into one mesh.
    ///
    /// For OBJ this keeps the file's vertex sharing across objects (only
    /// vertices used by some element are kept); for glTF it is the
    /// concatenation of [`objects`](Self::objects).
    pub mesh: Mesh,
    /// The same geometry per OBJ object/group (in file order) or per glTF
    /// mesh instance (in scene traversal order, one entry per node that
    /// carries a mesh).
    pub objects: Vec<LoadedObject>,
    /// Primitives that produced no triangles because they are points or
    /// lines: OBJ `l` and `p` statements and `f` elements with fewer than
    /// three vertices; glTF primitives of mode POINTS/LINES/LINE_LOOP/
    /// LINE_STRIP or without POSITION.
    pub skipped_primitives: usize,
    /// Primitives read, skipped ones included: OBJ `f`/`l`/`p` statements,
    /// or glTF primitive instances (a primitive of a mesh used by two nodes
    /// counts twice).
    pub primitives: usize,
}

/// Bounds on what a loader may produce, so that a small hostile file
/// (deep instancing, huge zero-filled accessors) cannot exhaust memory.
///
/// ```
/// use shadow_volume::io::load::{LoadError, LoadLimits};
/// let tiny = LoadLimits { max_triangles: 1, ..LoadLimits::default() };
/// let quad = b"v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n";
/// let err = shadow_volume::io::load::load_obj_from_bytes_with(quad, &tiny).unwrap_err();
/// assert!(matches!(err, LoadError::TooLarge { what: "triangle", .. }));
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LoadLimits {
    /// Most vertices in the merged mesh (default 2^26).
    pub max_vertices: usize,
    /// Most triangles in the merged mesh (default 2^26).
    pub max_triangles: usize,
    /// Deepest glTF node hierarchy accepted (default 1024).
    pub max_node_depth: usize,
    /// Most glTF instances (default 2^20): node visits (a node counts once
    /// per scene that reaches it) plus primitive instances. This bounds the
    /// work of walking many scenes over large node trees, or many nodes
    /// over meshes with many (even empty) primitives.
    pub max_instances: usize,
    /// Largest file read, in bytes (default 2^32): the model itself and
    /// each external glTF buffer.
    pub max_file_bytes: u64,
    /// Most elements, over all accessors of a glTF file together, of
    /// accessors without a buffer view (default 2^20). Their data is zeros
    /// (plus sparse substitutions) that the file does not contain, so
    /// without this bound a few hundred bytes could ask for gigabytes.
    pub max_zero_filled: usize,
}

impl Default for LoadLimits {
    /// 2^26 vertices, 2^26 triangles (about 800 MB each), depth 1024,
    /// 2^20 instances, files up to 4 GiB, 2^20 zero-filled elements.
    ///
    /// ```
    /// # use shadow_volume::io::load::LoadLimits;
    /// assert_eq!(LoadLimits::default().max_node_depth, 1024);
    /// ```
    fn default() -> Self {
        Self {
            max_vertices: 1 << 26,
            max_triangles: 1 << 26,
            max_node_depth: 1024,
            max_instances: 1 << 20,
            max_file_bytes: 1 << 32,
            max_zero_filled: 1 << 20,
        }
    }
}

impl LoadLimits {
    /// Checks that a mesh of `vertices` and `triangles` fits the limits.
    pub(crate) fn check(&self, vertices: usize, triangles: usize) -> Result<(), LoadError> {
        if vertices > self.max_vertices {
            return Err(LoadError::TooLarge {
                what: "vertex",
                limit: self.max_vertices,
            });
        }
        if triangles > self.max_triangles {
            return Err(LoadError::TooLarge {
                what: "triangle",
                limit: self.max_triangles,
            });
        }
        Ok(())
    }
}

/// Appends `object` to `merged`, mapping an overflow to
/// [`LoadError::InvalidMesh`].
pub(crate) fn append(merged: &mut Mesh, object: &Mesh) -> Result<(), LoadError> {
    merged.append(object).map_err(LoadError::InvalidMesh)
}
