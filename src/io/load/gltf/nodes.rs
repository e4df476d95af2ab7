//! Scenes, nodes and their hierarchy: which roots are walked, the
//! iterative walk with cycle detection and a depth limit, local transforms
//! composed parent-first, skinned nodes placed at the identity, and the
//! instancing of meshes (bounded by [`LoadLimits::max_instances`]; a
//! negative determinant reverses the winding to keep it counter-clockwise).

use ::gltf::json;
use glam::{DMat4, DQuat, DVec3, Vec3};

use super::primitive::Decoder;
use crate::io::load::{append, LoadError, LoadLimits, LoadedObject, LoadedScene};
use crate::mesh::Mesh;

/// Instances every mesh of the scenes to load: the default `scene`, or
/// every scene if there is none (without scenes: every root node; without
/// nodes: every mesh once).
pub(super) fn instance_scenes(
    root: &json::Root,
    decoder: &mut Decoder<'_>,
    limits: &LoadLimits,
) -> Result<LoadedScene, LoadError> {
    let mut out = Instancer {
        max_instances: limits.max_instances,
        ..Instancer::default()
    };
    let mut walker = Walker::new(root, limits);
    match &root.scene {
        Some(index) => {
            let scene = root
                .scenes
                .get(index.value())
                .ok_or_else(|| LoadError::Gltf(format!("default scene {index} does not exist")))?;
            walk(&mut walker, decoder, &mut out, &scene_roots(scene))?;
        }
        None if !root.scenes.is_empty() => {
            for scene in &root.scenes {
                walk(&mut walker, decoder, &mut out, &scene_roots(scene))?;
            }
        }
        None if !root.nodes.is_empty() => {
            let mut is_child = vec![false; root.nodes.len()];
            for child in root.nodes.iter().flat_map(|n| n.children.iter().flatten()) {
                if let Some(flag) = is_child.get_mut(child.value()) {
                    *flag = true;
                }
            }
            let roots: Vec<usize> = (0..root.nodes.len()).filter(|&n| !is_child[n]).collect();
            walk(&mut walker, decoder, &mut out, &roots)?;
        }
        None => {
            for m in 0..root.meshes.len() {
                let name = root.meshes[m]
                    .name
                    .clone()
                    .unwrap_or_else(|| format!("mesh {m}"));
                out.instance(decoder, m, name, None, &DMat4::IDENTITY)?;
            }
        }
    }
    out.finish()
}

fn scene_roots(scene: &json::Scene) -> Vec<usize> {
    scene.nodes.iter().map(|n| n.value()).collect()
}

/// Accumulates instances into the output scene.
#[derive(Default)]
struct Instancer {
    objects: Vec<LoadedObject>,
    vertices: usize,
    triangles: usize,
    primitives: usize,
    skipped: usize,
    /// Node visits plus primitive instances so far, and their limit.
    instances: usize,
    max_instances: usize,
}

impl Instancer {
    fn count_instances(&mut self, n: usize) -> Result<(), LoadError> {
        self.instances = self.instances.saturating_add(n);
        if self.instances > self.max_instances {
            return Err(LoadError::TooLarge {
                what: "instance",
                limit: self.max_instances,
            });
        }
        Ok(())
    }

    /// Adds one instance of mesh `m` under `world` (node `node`, if any).
    fn instance(
        &mut self,
        decoder: &mut Decoder<'_>,
        m: usize,
        name: String,
        node: Option<usize>,
        world: &DMat4,
    ) -> Result<(), LoadError> {
        let limits = *decoder.limits;
        let prims = decoder.mesh(m)?;
        self.count_instances(prims.len())?;
        let identity = *world == DMat4::IDENTITY;
        let flip = world.determinant() < 0.0;
        let mut object = Mesh::default();
        for (p, prim) in prims.iter().enumerate() {
            self.primitives += 1;
            let Some(prim) = prim else {
                self.skipped += 1;
                continue;
            };
            self.vertices = self.vertices.saturating_add(prim.positions().len());
            self.triangles = self.triangles.saturating_add(prim.triangles().len());
            limits.check(self.vertices, self.triangles)?;
            let positions: Vec<Vec3> = if identity {
                prim.positions().to_vec()
            } else {
                prim.positions()
                    .iter()
                    .map(|v| world.transform_point3(v.as_dvec3()).as_vec3())
                    .collect()
            };
            let triangles: Vec<[u32; 3]> = if flip {
                prim.triangles()
                    .iter()
                    .map(|t| [t[0], t[2], t[1]])
                    .collect()
            } else {
                prim.triangles().to_vec()
            };
            let placed = Mesh::new(positions, triangles).map_err(|source| match node {
                Some(node) => LoadError::Primitive {
                    mesh: m,
                    primitive: p,
                    reason: format!("after the transform of node {node}: {source}"),
                },
                None => LoadError::InvalidPrimitive {
                    mesh: m,
                    primitive: p,
                    source,
                },
            })?;
            append(&mut object, &placed)?;
        }
        self.objects.push(LoadedObject { name, mesh: object });
        Ok(())
    }

    fn finish(self) -> Result<LoadedScene, LoadError> {
        let mut mesh = Mesh::default();
        for object in &self.objects {
            append(&mut mesh, &object.mesh)?;
        }
        Ok(LoadedScene {
            mesh,
            objects: self.objects,
            skipped_primitives: self.skipped,
            primitives: self.primitives,
        })
    }
}

/// A node's local transform, or why it is unusable.
fn local_transform(node: &json::Node) -> Result<DMat4, String> {
    let matrix = if let Some(m) = node.matrix {
        // column-major: the last row is elements 3, 7, 11, 15; a node's
        // matrix must be a TRS transform (glTF 2.0, 5.25 "Node")
        let last = [m[3], m[7], m[11], m[15]];
        if last != [0.0, 0.0, 0.0, 1.0] {
            return Err(format!(
                "matrix is projective (its last row is {last:?}, not [0, 0, 0, 1]): \
                 a node's matrix must be translation · rotation · scale"
            ));
        }
        DMat4::from_cols_array(&m.map(f64::from))
    } else {
        let t = node.translation.unwrap_or([0.0; 3]).map(f64::from);
        let s = node.scale.unwrap_or([1.0; 3]).map(f64::from);
        let [x, y, z, w] = node
            .rotation
            .map_or([0.0, 0.0, 0.0, 1.0], |q| q.0)
            .map(f64::from);
        let q = DQuat::from_xyzw(x, y, z, w);
        let len = q.length();
        if !(len.is_finite() && len > 0.0) {
            return Err(format!(
                "rotation {:?} is not a unit quaternion",
                [x, y, z, w]
            ));
        }
        DMat4::from_scale_rotation_translation(DVec3::from(s), q / len, DVec3::from(t))
    };
    if matrix.is_finite() {
        Ok(matrix)
    } else {
        Err("transform has a non-finite value".to_owned())
    }
}

/// Walks the node trees under `roots` iteratively, instancing every mesh.
///
/// The walker's per-node state is reset afterwards (only for the nodes this
/// walk touched), so walking many scenes costs what they contain.
fn walk(
    walker: &mut Walker<'_>,
    decoder: &mut Decoder<'_>,
    out: &mut Instancer,
    roots: &[usize],
) -> Result<(), LoadError> {
    let result = walk_trees(walker, decoder, out, roots);
    for n in walker.touched.drain(..) {
        if let Some(state) = walker.state.get_mut(n) {
            *state = Visit::Unseen;
        }
    }
    result
}

fn walk_trees(
    walker: &mut Walker<'_>,
    decoder: &mut Decoder<'_>,
    out: &mut Instancer,
    roots: &[usize],
) -> Result<(), LoadError> {
    let root = walker.root;
    // (node, its world transform, next child to visit)
    let mut stack: Vec<(usize, DMat4, usize)> = Vec::new();
    for &r in roots {
        let world = walker.enter(r, None, &DMat4::IDENTITY, 0, out, decoder)?;
        stack.push((r, world, 0));
        while let Some(top) = stack.last_mut() {
            let (n, world, next) = *top;
            let child = root
                .nodes
                .get(n)
                .and_then(|node| node.children.as_deref())
                .and_then(|children| children.get(next));
            if let Some(child) = child {
                top.2 += 1;
                let depth = stack.len();
                let child_world =
                    walker.enter(child.value(), Some(n), &world, depth, out, decoder)?;
                stack.push((child.value(), child_world, 0));
            } else {
                if let Some(state) = walker.state.get_mut(n) {
                    *state = Visit::Done;
                }
                stack.pop();
            }
        }
    }
    Ok(())
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Visit {
    Unseen,
    OnPath,
    Done,
}

/// Per-node visit state for walking node trees.
struct Walker<'a> {
    root: &'a json::Root,
    state: Vec<Visit>,
    /// Nodes whose state is not `Unseen`.
    touched: Vec<usize>,
    max_depth: usize,
}

impl<'a> Walker<'a> {
    fn new(root: &'a json::Root, limits: &LoadLimits) -> Self {
        Self {
            root,
            state: vec![Visit::Unseen; root.nodes.len()],
            touched: Vec::new(),
            max_depth: limits.max_node_depth,
        }
    }
}

impl Walker<'_> {
    /// Visits node `n` (at `depth`, under `parent`): checks it, instances its
    /// mesh and returns its world transform.
    fn enter(
        &mut self,
        n: usize,
        parent: Option<usize>,
        parent_world: &DMat4,
        depth: usize,
        out: &mut Instancer,
        decoder: &mut Decoder<'_>,
    ) -> Result<DMat4, LoadError> {
        let node_err = |node: usize, reason: String| LoadError::Node { node, reason };
        let root = self.root;
        let (Some(node), Some(state)) = (root.nodes.get(n), self.state.get_mut(n)) else {
            return Err(match parent {
                Some(p) => node_err(p, format!("child {n} does not exist")),
                None => {
                    LoadError::Gltf(format!("a scene refers to node {n}, which does not exist"))
                }
            });
        };
        match *state {
            Visit::Unseen => {}
            Visit::OnPath => return Err(node_err(n, "is its own ancestor (cycle)".to_owned())),
            Visit::Done => {
                return Err(node_err(
                    n,
                    "is reached twice (a node may have only one parent)".to_owned(),
                ))
            }
        }
        out.count_instances(1)?;
        if depth >= self.max_depth {
            return Err(node_err(
                n,
                format!("hierarchy is deeper than the limit of {}", self.max_depth),
            ));
        }
        *state = Visit::OnPath;
        self.touched.push(n);
        let world = *parent_world * local_transform(node).map_err(|r| node_err(n, r))?;
        if let Some(mesh) = &node.mesh {
            let m = mesh.value();
            let Some(mesh) = root.meshes.get(m) else {
                return Err(node_err(n, format!("mesh {m} does not exist")));
            };
            let name = node
                .name
                .clone()
                .or_else(|| mesh.name.clone())
                .unwrap_or_else(|| format!("node {n}"));
            // Skins: the transform of a skinned mesh's node is ignored.
            let placement = if node.skin.is_some() {
                DMat4::IDENTITY
            } else {
                world
            };
            out.instance(decoder, m, name, Some(n), &placement)?;
        }
        Ok(world)
    }
}
