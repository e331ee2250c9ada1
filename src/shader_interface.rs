//! The one definition of what the Rust side and the GLSL share: limits, descriptor
//! bindings, enum ids and specialization-constant ids.
//!
//! This file is plain constants on purpose (and the text of the one include written
//! from them, [`fixed_words_glsl`]): `build.rs` includes it too (`#[path]`) and
//! hands every entry of [`GLSL_DEFINES`] to shaderc as a macro definition, so the
//! shaders read `MAX_LIGHTS`, `BINDING_FRAME`, `MODEL_PHONG` or `SPEC_LIGHT_KINDS`
//! from here and nowhere else. The Rust enums take their discriminants from these
//! constants, and a test (`src/render/interface_tests.rs`) reads every field of every
//! shader-visible struct back through a compute shader, so a field moved on one side
//! only fails.

// build.rs uses the table, not every constant; the enum ids are named after the Rust
// variants they stand for.
#![allow(dead_code, missing_docs)]

/// How a constant is written in GLSL.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GlslType {
    /// `8`: array sizes, bindings, constant ids (layout qualifiers take these).
    Int,
    /// `8u`: compared with `uint` specialization constants and fields.
    Uint,
}

/// Defines each constant once, as a Rust `const` and as an entry of [`GLSL_DEFINES`].
macro_rules! shader_constants {
    ($($(#[$doc:meta])* $name:ident = $value:expr, $glsl:ident;)*) => {
        $($(#[$doc])* pub const $name: u32 = $value;)*
        /// Every constant the shaders see, as `#define NAME VALUE`.
        pub const GLSL_DEFINES: &[(&str, u32, GlslType)] =
            &[$((stringify!($name), $name, GlslType::$glsl)),*];
    };
}

shader_constants! {
    /// Lights a scene may have: the length of `FrameUniforms::lights`.
    MAX_LIGHTS = 8, Int;

    // Descriptor set 0, bound once per frame: the scene.
    /// The per-frame uniform block (`FrameUniforms`).
    BINDING_FRAME = 0, Int;
    /// The objects' transforms (storage buffer).
    BINDING_OBJECTS = 1, Int;
    /// The equirectangular environment map.
    BINDING_ENVIRONMENT_MAP = 2, Int;
    /// The backdrop image.
    BINDING_BACKDROP = 3, Int;
    /// The shadow-map atlas.
    BINDING_SHADOW_ATLAS = 4, Int;

    // Descriptor set 1, bound per material: its parameters and its texture maps. Not an
    // array indexed by the material: a SIMD driver such as llvmpipe samples an indexed
    // sampler array by trying every element, and gathers an indexed storage buffer lane
    // by lane, where a uniform block of its own is one broadcast load.
    /// The set number of a material's parameters and maps.
    SET_MATERIAL = 1, Int;
    /// The material's parameters (a uniform block holding one `Material`).
    BINDING_MATERIAL = 2, Int;
    /// The diffuse (colour) map.
    BINDING_DIFFUSE_MAP = 0, Int;
    /// The specular map.
    BINDING_SPECULAR_MAP = 1, Int;
    /// The tangent-space normal map.
    BINDING_NORMAL_MAP = 3, Int;
    /// The emissive map.
    BINDING_EMISSIVE_MAP = 4, Int;
    /// The ambient-occlusion map.
    BINDING_OCCLUSION_MAP = 5, Int;
    /// The metallic-roughness map.
    BINDING_METALLIC_ROUGHNESS_MAP = 6, Int;

    // Reflection models: `Brdf` in src/scene/material.rs.
    MODEL_LAMBERT = 0, Uint;
    MODEL_PHONG = 1, Uint;
    MODEL_BLINN_PHONG = 2, Uint;
    MODEL_PHONG_NORMALIZED = 3, Uint;
    MODEL_BLINN_PHONG_NORMALIZED = 4, Uint;
    MODEL_OREN_NAYAR = 5, Uint;
    MODEL_COOK_TORRANCE = 6, Uint;
    MODEL_COOK_TORRANCE_BECKMANN = 7, Uint;
    MODEL_ANISO_GGX = 8, Uint;
    MODEL_WARD = 9, Uint;
    MODEL_MIRROR = 10, Uint;
    MODEL_GLASS = 11, Uint;

    // Shading modes: `Shading`.
    SHADING_FLAT = 0, Uint;
    SHADING_GOURAUD = 1, Uint;
    SHADING_PHONG = 2, Uint;

    // What a picture shows: `Component`.
    COMPONENT_ALL = 0, Uint;
    COMPONENT_AMBIENT = 1, Uint;
    COMPONENT_DIFFUSE = 2, Uint;
    COMPONENT_SPECULAR = 3, Uint;
    COMPONENT_NORMAL = 4, Uint;
    COMPONENT_DEPTH = 5, Uint;
    COMPONENT_UV = 6, Uint;

    // How a diffuse map joins the lit colour: `TextureBlend`.
    TEXTURE_BLEND_MODULATE = 0, Uint;
    TEXTURE_BLEND_REPLACE = 1, Uint;
    TEXTURE_BLEND_DECAL = 2, Uint;
    TEXTURE_BLEND_ALBEDO = 3, Uint;
    TEXTURE_BLEND_BASE_COLOR = 4, Uint;

    // How a material's alpha is used: `AlphaMode`.
    ALPHA_BLEND = 0, Uint;
    ALPHA_OPAQUE = 1, Uint;
    ALPHA_MASK = 2, Uint;

    // Kinds of light: `LightKind`. Two bits each in `SPEC_LIGHT_KINDS`.
    LIGHT_POINT = 0, Uint;
    LIGHT_DIRECTIONAL = 1, Uint;
    LIGHT_SPOT = 2, Uint;
    /// Bits per light in `SPEC_LIGHT_KINDS`.
    LIGHT_KIND_BITS = 2, Uint;

    // What is behind the objects: `Background`, and a backdrop image over it.
    BACKGROUND_COLOR = 0, Uint;
    BACKGROUND_SKY = 1, Uint;
    BACKGROUND_MAP = 2, Uint;
    /// The sky pass shows the backdrop image (the environment stays what mirrors see).
    BACKGROUND_BACKDROP = 3, Uint;

    // Specialization-constant ids (`layout(constant_id = …)` in shaders/include/variant.glsl):
    // everything a pipeline variant fixes, so the driver compiles away what it does not use.
    /// The reflection model, `MODEL_*`.
    SPEC_MODEL = 0, Int;
    /// The shading mode, `SHADING_*`.
    SPEC_SHADING = 1, Int;
    /// The component shown, `COMPONENT_*`.
    SPEC_COMPONENT = 2, Int;
    /// How many lights are summed (0 to `MAX_LIGHTS`).
    SPEC_LIGHT_COUNT = 3, Int;
    /// Light j's kind in bits `2j..2j+2`.
    SPEC_LIGHT_KINDS = 4, Int;
    /// Bit j: light j casts shadows.
    SPEC_SHADOW_MASK = 5, Int;
    /// 1: the material has a diffuse map.
    SPEC_DIFFUSE_MAP = 6, Int;
    /// 1: the material has a specular map.
    SPEC_SPECULAR_MAP = 7, Int;
    /// The diffuse map's `TEXTURE_BLEND_*`.
    SPEC_BLEND = 8, Int;
    /// `BACKGROUND_*`: what the sky pass draws and what mirrors and glass reflect.
    SPEC_BACKGROUND = 9, Int;
    /// 1: per-vertex colours are clamped to [0, 1] (an 8-bit target, as OpenGL does).
    SPEC_CLAMP_VERTEX_COLOR = 10, Int;
    /// Bit j: light j is attenuated, its (k0, k1, k2) not OpenGL's default (1, 0, 0).
    SPEC_ATTENUATION_MASK = 11, Int;
    /// 1: the material lets what is behind show through (its opacity is read).
    SPEC_TRANSPARENT = 12, Int;
    /// The material's `ALPHA_*`.
    SPEC_ALPHA_MODE = 13, Int;
    /// 1: the material has a normal map.
    SPEC_NORMAL_MAP = 14, Int;
    /// 1: the material gives off light (an emissive colour, maybe with a map).
    SPEC_EMISSIVE = 15, Int;
    /// 1: the material has an emissive map.
    SPEC_EMISSIVE_MAP = 16, Int;
    /// 1: the material has an ambient-occlusion map.
    SPEC_OCCLUSION_MAP = 17, Int;
    /// 1: the material has a metallic-roughness map.
    SPEC_METALLIC_ROUGHNESS_MAP = 18, Int;
    /// 1: something samples the material's maps or shows the texture coordinates.
    SPEC_USES_UV = 19, Int;
    /// 1: the tangent frame is read (an anisotropic model, or a normal map bending the
    /// normal in it).
    SPEC_USES_TANGENT = 20, Int;
    /// 1: the specular light travels apart from the ambient and diffuse light (an albedo
    /// map colours the one and not the other).
    SPEC_SEPARATE_SPECULAR = 21, Int;
    /// 1: the lights' values are the constants from `SPEC_LIGHT_WORDS` on, not the
    /// frame's uniform block (they are the same for every frame of a prepared scene).
    SPEC_FIXED_LIGHTS = 22, Int;
    /// 1: the material's values are the constants from `SPEC_MATERIAL_WORDS` on, not its
    /// uniform block (where one material alone draws with the pipeline).
    SPEC_FIXED_MATERIAL = 23, Int;
    /// The wireframe pass (shaders/wire.vert and wire.frag): 1 where its edges are found
    /// from barycentric coordinates on filled triangles, 0 where it draws lines.
    SPEC_BARYCENTRIC = 24, Int;
    /// 1: the pipeline culls back faces, so every fragment it shades is of a front face
    /// (`gl_FrontFacing` is true) and the two-sided normal needs no choice.
    SPEC_BACK_FACES_CULLED = 25, Int;
    /// 1: the environment's values and the exposure (`Environment` of
    /// fixed_values.glsl) are the constants from `SPEC_ENVIRONMENT_WORDS` on, not the
    /// frame's uniform block (no frame of a prepared scene changes them).
    SPEC_FIXED_ENVIRONMENT = 26, Int;
    /// Words (32 bits) of one `Light` of scene.glsl (std140): `GpuLight`.
    LIGHT_WORDS = 32, Int;
    /// Words of one `Material` of material.glsl: `GpuMaterial`.
    MATERIAL_WORDS = 28, Int;
    /// Words of the fixed environment (`FrameUniforms::environment_words`): the
    /// exposure, the background colour, the sky's zenith, horizon and ground, the
    /// environment map's intensity.
    ENVIRONMENT_WORDS = 14, Int;
    /// The first of the `MATERIAL_WORDS` constants holding a fixed material's block,
    /// word by word in memory order.
    SPEC_MATERIAL_WORDS = 64, Int;
    /// The first of the `ENVIRONMENT_WORDS` constants holding the fixed environment.
    SPEC_ENVIRONMENT_WORDS = 96, Int;
    /// The first of the `MAX_LIGHTS × LIGHT_WORDS` constants holding the fixed lights'
    /// blocks: light j's word k is constant `SPEC_LIGHT_WORDS + LIGHT_WORDS·j + k`.
    SPEC_LIGHT_WORDS = 128, Int;

    // The mesh shaders' varyings: bit `1 << location` of `VARYINGS`, the macro that
    // build.rs defines for each compiled pair of `shaders/mesh.vert` and `mesh.frag`
    // (shaders/include/mesh_varyings.glsl). An input a fragment shader declares costs
    // its interpolation set-up for every triangle even where the shader never reads
    // it, and a specialization constant cannot take a declaration away, so each set a
    // variant can need is a pair of modules of its own (`MESH_VARYING_SETS`).
    /// World-space position (Phong shading).
    VARYING_WORLD_POSITION = 1 << 0, Int;
    /// World-space normal (Phong shading).
    VARYING_WORLD_NORMAL = 1 << 1, Int;
    /// Texture coordinates.
    VARYING_UV = 1 << 2, Int;
    /// World-space tangent and handedness (Phong shading of a model that reads it).
    VARYING_WORLD_TANGENT = 1 << 3, Int;
    /// Per-vertex ambient and diffuse light, or the whole colour (Gouraud shading).
    VARYING_VERTEX_BASE = 1 << 4, Int;
    /// Per-vertex specular light kept apart (Gouraud shading under an albedo map).
    VARYING_VERTEX_SPECULAR = 1 << 5, Int;
    /// The face's ambient and diffuse light, or its colour (flat shading).
    VARYING_FACE_BASE = 1 << 6, Int;
    /// The face's specular light kept apart (flat shading under an albedo map).
    VARYING_FACE_SPECULAR = 1 << 7, Int;
    /// World-space vector from the point to the eye, the camera's position less the
    /// point's (Phong shading). Interpolated it is the vector the fragment would form
    /// from the interpolated position (both are linear in it), without reading the
    /// camera's uniform position in every fragment, which llvmpipe loads for every
    /// block it shades.
    VARYING_TO_EYE = 1 << 8, Int;
}

/// Every set of varyings a mesh variant can ask for, one compiled pair of mesh shaders
/// each: Phong shading's position, normal and vector to the eye with or without the
/// texture coordinates and the tangent; Gouraud's and flat shading's light, with the
/// coordinates, and with the specular light apart (only under an albedo map, so only
/// with the coordinates).
pub const MESH_VARYING_SETS: &[u32] = {
    const PHONG: u32 = VARYING_WORLD_POSITION | VARYING_WORLD_NORMAL | VARYING_TO_EYE;
    &[
        PHONG,
        PHONG | VARYING_UV,
        PHONG | VARYING_WORLD_TANGENT,
        PHONG | VARYING_UV | VARYING_WORLD_TANGENT,
        VARYING_VERTEX_BASE,
        VARYING_VERTEX_BASE | VARYING_UV,
        VARYING_VERTEX_BASE | VARYING_UV | VARYING_VERTEX_SPECULAR,
        VARYING_FACE_BASE,
        VARYING_FACE_BASE | VARYING_UV,
        VARYING_FACE_BASE | VARYING_UV | VARYING_FACE_SPECULAR,
    ]
};

// The fixed values' constants follow the flags and do not overlap.
const _: () = assert!(
    SPEC_FIXED_MATERIAL < SPEC_MATERIAL_WORDS
        && SPEC_BARYCENTRIC < SPEC_MATERIAL_WORDS
        && SPEC_BACK_FACES_CULLED < SPEC_MATERIAL_WORDS
        && SPEC_FIXED_ENVIRONMENT < SPEC_MATERIAL_WORDS
);
const _: () = assert!(SPEC_MATERIAL_WORDS + MATERIAL_WORDS <= SPEC_ENVIRONMENT_WORDS);
const _: () = assert!(SPEC_ENVIRONMENT_WORDS + ENVIRONMENT_WORDS <= SPEC_LIGHT_WORDS);
// The blocks are handed on in 16-byte rows.
const _: () = assert!(MATERIAL_WORDS % 4 == 0 && LIGHT_WORDS % 4 == 0);

/// The include `build.rs` writes for every shader: the fixed values'
/// specialization constants (one per word; GLSL has no array of them), and
/// `fixed_light(j)` and `fixed_material()`, which hand their blocks' 16-byte rows (as
/// `uvec4`) to `light_from_rows` and `material_from_rows` of
/// shaders/include/fixed_values.glsl, where the fields are laid out, and
/// `fixed_environment()`, which hands the environment's words to
/// `environment_from_words` there.
pub const FIXED_WORDS_INCLUDE: &str = "fixed_words.glsl";

/// The text of [`FIXED_WORDS_INCLUDE`].
pub fn fixed_words_glsl() -> String {
    let mut text = String::from(
        "// @generated by build.rs from src/shader_interface.rs: the fixed values' words.\n",
    );
    let mut declare = |name: &str, first: u32, count: u32| {
        for i in 0..count {
            text.push_str(&format!(
                "layout(constant_id = {}) const uint {name}_{i} = 0u;\n",
                first + i
            ));
        }
    };
    declare("FIXED_MATERIAL_WORD", SPEC_MATERIAL_WORDS, MATERIAL_WORDS);
    declare(
        "FIXED_ENVIRONMENT_WORD",
        SPEC_ENVIRONMENT_WORDS,
        ENVIRONMENT_WORDS,
    );
    declare(
        "FIXED_LIGHT_WORD",
        SPEC_LIGHT_WORDS,
        MAX_LIGHTS * LIGHT_WORDS,
    );
    // Words first..first + 4·rows as that many uvec4 arguments.
    let rows = |name: &str, first: u32, rows: u32| {
        (0..rows)
            .map(|r| {
                let words: Vec<String> = (0..4)
                    .map(|c| format!("{name}_{}", first + 4 * r + c))
                    .collect();
                format!("uvec4({})", words.join(", "))
            })
            .collect::<Vec<_>>()
            .join(",\n        ")
    };
    text.push_str(&format!(
        "Material fixed_material() {{\n    return material_from_rows(\n        {});\n}}\n",
        rows("FIXED_MATERIAL_WORD", 0, MATERIAL_WORDS / 4)
    ));
    let environment: Vec<String> = (0..ENVIRONMENT_WORDS)
        .map(|i| format!("FIXED_ENVIRONMENT_WORD_{i}"))
        .collect();
    text.push_str(&format!(
        "Environment fixed_environment() {{\n    return environment_from_words(uint[{ENVIRONMENT_WORDS}](\n        {}));\n}}\n",
        environment.join(", ")
    ));
    text.push_str("Light fixed_light(uint j) {\n    switch (j) {\n");
    for j in 0..MAX_LIGHTS {
        text.push_str(&format!(
            "    case {j}u: return light_from_rows(\n        {});\n",
            rows("FIXED_LIGHT_WORD", j * LIGHT_WORDS, LIGHT_WORDS / 4)
        ));
    }
    text.push_str(&format!(
        "    default: return light_from_rows(\n        {});\n    }}\n}}\n",
        vec!["uvec4(0u)"; (LIGHT_WORDS / 4) as usize].join(", ")
    ));
    text
}

/// The shaders compiled once per entry of [`MESH_VARYING_SETS`], with `VARYINGS`
/// defined as that set, and once per entry of [`LIGHT_SLOT_BOUNDS`] for each.
pub const VARIED_BY_VARYINGS: &[&str] = &["mesh.vert", "mesh.frag"];

/// How many light slots a compiled pair of mesh shaders holds (`LIGHT_SLOTS`, the macro
/// build.rs defines besides `VARYINGS`): a pipeline is built from the pair with the
/// fewest slots that hold its scene's lights ([`light_slots_for`]). A slot past
/// `LIGHT_COUNT` folds away once the constants are known, but the driver inlines the
/// lighting — every model — into each slot before it folds anything, so slots a
/// module does not have are compile time saved (docs/benchmarks.md).
pub const LIGHT_SLOT_BOUNDS: &[u32] = &[1, 2, 4, MAX_LIGHTS];

/// The fewest light slots of [`LIGHT_SLOT_BOUNDS`] that hold `lights` lights (past
/// `MAX_LIGHTS`, all of them: no more are drawn).
pub fn light_slots_for(lights: u32) -> u32 {
    LIGHT_SLOT_BOUNDS
        .iter()
        .copied()
        .find(|&slots| slots >= lights)
        .unwrap_or(MAX_LIGHTS)
}
