//! The objects of a sequence that do not move, compiled once: a frame's
//! still objects become one shared collection, and the next frame of the
//! same scene takes it instead of compiling them again.

use super::aggregate::{Aggregate, Instance};
use super::{Compiler, SceneError, SceneGraph};
use crate::material::Material;
use std::sync::Arc;

/// The still objects of a sequence, compiled by its first frame.
#[derive(Default)]
pub struct StillShapes {
    kept: Option<Kept>,
}

struct Kept {
    /// Which objects were still, and the size of the material table then:
    /// a graph that differs in either is compiled afresh.
    mask: Vec<bool>,
    materials: usize,
    shapes: Arc<Aggregate>,
    /// The materials their compile bound to node spaces, which the moving
    /// objects' bindings follow in the table.
    bound: Vec<Material>,
    /// The collection's overlap bound, once a frame has measured it.
    overlap: Option<u64>,
}

impl StillShapes {
    /// The overlap bound of the kept collection, if measured.
    pub(super) fn overlap(&self) -> Option<u64> {
        self.kept.as_ref().and_then(|k| k.overlap)
    }

    /// Keeps the overlap bound of the kept collection.
    pub(super) fn set_overlap(&mut self, overlap: Option<u64>) {
        if let Some(kept) = &mut self.kept {
            kept.overlap = overlap;
        }
    }

    /// The collection of the objects `mask` marks still: kept from an
    /// earlier frame of the same scene, or compiled now by `compiler` (whose
    /// bound materials then start with theirs either way).
    pub(super) fn take_or_compile(
        &mut self,
        graph: &SceneGraph,
        mask: &[bool],
        compiler: &mut Compiler,
    ) -> Result<Arc<Aggregate>, SceneError> {
        if let Some(kept) = &self.kept
            && kept.mask == mask
            && kept.materials == graph.materials.len()
        {
            compiler.bound.clone_from(&kept.bound);
            return Ok(kept.shapes.clone());
        }
        let mut instances: Vec<Instance> = Vec::new();
        for (i, node) in graph.objects.iter().enumerate() {
            if !mask[i] {
                compiler.flatten_object(i, node, &mut instances)?;
            }
        }
        let shapes = Arc::new(Aggregate::new(instances));
        self.kept = Some(Kept {
            mask: mask.to_vec(),
            materials: graph.materials.len(),
            shapes: shapes.clone(),
            bound: compiler.bound.clone(),
            overlap: None,
        });
        Ok(shapes)
    }
}
