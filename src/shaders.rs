//! SPIR-V of every shader under `shaders/`, compiled by `build.rs`.
include!(concat!(env!("OUT_DIR"), "/shaders.rs"));

/// The vertex and fragment module of the mesh shaders compiled for `varyings` with
/// `light_slots` light slots, or `None` where that set is not one of
/// `shader_interface::MESH_VARYING_SETS` or the slots not one of `LIGHT_SLOT_BOUNDS`.
pub fn mesh_modules(varyings: u32, light_slots: u32) -> Option<(&'static [u32], &'static [u32])> {
    let compiled_for = |table: &'static [(u32, u32, &'static [u32])]| {
        table
            .iter()
            .find(|(set, slots, _)| *set == varyings && *slots == light_slots)
            .map(|(_, _, words)| *words)
    };
    Some((compiled_for(MESH_VERT)?, compiled_for(MESH_FRAG)?))
}
