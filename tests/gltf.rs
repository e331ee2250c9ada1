//! glTF 2.0 loading: what the loader makes of each feature (node transforms, index
//! widths, normals, tangents, materials, samplers, lights, the camera), the scene file
//! and `--mesh` around it, every refusal with its message, no panic on broken input,
//! and a render of a glTF material against the same scene written as OBJ + TOML.

mod common;

use std::path::{Path, PathBuf};

use base64::Engine as _;
use glam::{Mat4, Quat, Vec3};
use serde_json::{Value, json};
use shadelab::PixelFormat;
use shadelab::scene::gltf::{GltfModel, load_gltf, parse_gltf};
use shadelab::scene::{
    AlphaMode, Brdf, ColorSpace, Filter, LightKind, Material, Scene, SceneError, TextureBlend, Wrap,
};

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A glTF file under construction: one buffer, its views and accessors.
#[derive(Default)]
struct Builder {
    data: Vec<u8>,
    views: Vec<Value>,
    accessors: Vec<Value>,
}

impl Builder {
    fn view(&mut self, bytes: &[u8]) -> usize {
        while self.data.len() % 4 != 0 {
            self.data.push(0);
        }
        self.views
            .push(json!({"buffer": 0, "byteOffset": self.data.len(), "byteLength": bytes.len()}));
        self.data.extend_from_slice(bytes);
        self.views.len() - 1
    }

    fn accessor(&mut self, bytes: &[u8], component: u32, count: usize, kind: &str) -> usize {
        let view = self.view(bytes);
        self.accessors.push(
            json!({"bufferView": view, "componentType": component, "count": count, "type": kind}),
        );
        self.accessors.len() - 1
    }

    fn floats(&mut self, values: &[f32], kind: &str, width: usize) -> usize {
        let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
        let accessor = self.accessor(&bytes, 5126, values.len() / width, kind);
        if kind == "VEC3" {
            // glTF asks for the bounds of positions.
            let bound = |pick: fn(f32, f32) -> f32| {
                (0..3)
                    .map(|c| values.chunks(3).map(|v| v[c]).fold(values[c], pick))
                    .collect::<Vec<f32>>()
            };
            self.accessors[accessor]["min"] = json!(bound(f32::min));
            self.accessors[accessor]["max"] = json!(bound(f32::max));
        }
        accessor
    }

    /// The document with `meshes`, `nodes` and more from `rest`, its buffer a data URI.
    fn document(&self, rest: Value) -> Value {
        let uri = format!(
            "data:application/octet-stream;base64,{}",
            base64::engine::general_purpose::STANDARD.encode(&self.data)
        );
        let mut doc = json!({
            "asset": {"version": "2.0"},
            "buffers": [{"byteLength": self.data.len(), "uri": uri}],
            "bufferViews": self.views,
            "accessors": self.accessors,
        });
        for (k, v) in rest.as_object().unwrap() {
            doc[k] = v.clone();
        }
        doc
    }
}

/// A right triangle in the XY plane facing +Z, u along +X, v down the image.
const TRIANGLE: [f32; 9] = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0];
const TRIANGLE_UV: [f32; 6] = [0.0, 1.0, 1.0, 1.0, 0.0, 0.0];

/// A one-triangle file whose primitive is `primitive` plus POSITION, drawn by one node.
fn triangle_file(builder: &mut Builder, mut primitive: Value, rest: Value) -> Value {
    let position = builder.floats(&TRIANGLE, "VEC3", 3);
    primitive["attributes"]["POSITION"] = json!(position);
    let mut doc = builder.document(json!({
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"name": "tri", "primitives": [primitive]}],
    }));
    for (k, v) in rest.as_object().unwrap() {
        doc[k] = v.clone();
    }
    doc
}

fn no_files(path: &Path, _limit: u64) -> std::io::Result<Vec<u8>> {
    Err(std::io::Error::new(
        std::io::ErrorKind::NotFound,
        format!("no file {}", path.display()),
    ))
}

fn parse(doc: &Value) -> Result<GltfModel, SceneError> {
    parse_gltf(
        doc.to_string().as_bytes(),
        Path::new("test.gltf"),
        &no_files,
    )
}

fn refused(doc: &Value) -> String {
    match parse(doc) {
        Ok(_) => panic!("accepted: {doc}"),
        Err(e) => e.to_string(),
    }
}

fn assert_near(a: Vec3, b: Vec3, what: &str) {
    assert!((a - b).length() < 1e-5, "{what}: {a} != {b}");
}

#[test]
fn node_transforms_compose_down_the_hierarchy() {
    let mut builder = Builder::default();
    let parent = Mat4::from_translation(Vec3::X);
    let doc = triangle_file(
        &mut builder,
        json!({"attributes": {}}),
        json!({
            "nodes": [
                {"matrix": parent.to_cols_array(), "children": [1]},
                {
                    "mesh": 0,
                    "translation": [0.0, 1.0, 0.0],
                    "rotation": Quat::from_rotation_z(std::f32::consts::FRAC_PI_2).to_array(),
                    "scale": [2.0, 2.0, 2.0],
                },
            ],
        }),
    );
    let model = parse(&doc).unwrap();
    assert_eq!(model.objects.len(), 1);
    let object = &model.objects[0];
    // (1, 0, 0): scaled to (2, 0, 0), turned to (0, 2, 0), moved to (0, 3, 0), then (1, 3, 0).
    let moved = object.transform.transform_point3(Vec3::X);
    assert_near(moved, Vec3::new(1.0, 3.0, 0.0), "the vertex (1, 0, 0)");
    assert!(
        object.name.contains("mesh 0 (`tri`) primitive 0"),
        "{}",
        object.name
    );
    // The merged mesh --mesh draws has the vertex where the matrices say too.
    let merged = model.merged_mesh();
    assert!(
        merged
            .vertices
            .iter()
            .any(|v| (Vec3::from(v.position) - Vec3::new(1.0, 3.0, 0.0)).length() < 1e-5)
    );
}

#[test]
fn indices_of_every_width_and_none_give_one_triangle() {
    let mut meshes = Vec::new();
    for (component, bytes) in [
        (5121u32, vec![0u8, 1, 2]),
        (
            5123,
            [0u16, 1, 2].iter().flat_map(|i| i.to_le_bytes()).collect(),
        ),
        (
            5125,
            [0u32, 1, 2].iter().flat_map(|i| i.to_le_bytes()).collect(),
        ),
    ] {
        let mut builder = Builder::default();
        let indices = builder.accessor(&bytes, component, 3, "SCALAR");
        let doc = triangle_file(
            &mut builder,
            json!({"attributes": {}, "indices": indices}),
            json!({}),
        );
        meshes.push(parse(&doc).unwrap().objects[0].mesh.clone());
    }
    let mut builder = Builder::default();
    let doc = triangle_file(&mut builder, json!({"attributes": {}}), json!({}));
    meshes.push(parse(&doc).unwrap().objects[0].mesh.clone());
    for mesh in &meshes {
        assert_eq!(mesh.triangle_count(), 1);
        assert_eq!(**mesh, *meshes[0]);
    }
}

/// The triangle as a strip and as a fan of its three corners (mode 5 and 6): the same
/// mesh as the list, wound the same way.
#[test]
fn a_strip_and_a_fan_give_the_lists_triangle() {
    let mesh = |mode: Option<u32>| {
        let mut builder = Builder::default();
        let mut primitive = json!({"attributes": {}});
        if let Some(mode) = mode {
            primitive["mode"] = json!(mode);
        }
        let doc = triangle_file(&mut builder, primitive, json!({}));
        parse(&doc).unwrap().objects[0].mesh.clone()
    };
    let list = mesh(None);
    for mode in [5, 6] {
        assert_eq!(*mesh(Some(mode)), *list, "mode {mode}");
    }
}

#[test]
fn missing_normals_are_computed_flat_and_given_ones_kept() {
    let mut builder = Builder::default();
    let doc = triangle_file(&mut builder, json!({"attributes": {}}), json!({}));
    let mesh = parse(&doc).unwrap().objects[0].mesh.clone();
    assert!(mesh.vertices.iter().all(|v| v.normal == [0.0, 0.0, 1.0]));

    let mut builder = Builder::default();
    let normal = builder.floats(&[0.0, 0.0, 2.0, 0.0, 0.0, 2.0, 0.0, 0.0, 2.0], "VEC3", 3);
    let doc = triangle_file(
        &mut builder,
        json!({"attributes": {"NORMAL": normal}}),
        json!({}),
    );
    let mesh = parse(&doc).unwrap().objects[0].mesh.clone();
    assert!(
        mesh.vertices.iter().all(|v| v.normal == [0.0, 0.0, 1.0]),
        "normalised"
    );
}

/// A 1×1 PNG, for files whose textures must decode.
fn png() -> Vec<u8> {
    let mut bytes = Vec::new();
    image::RgbaImage::from_pixel(1, 1, image::Rgba([255, 255, 255, 255]))
        .write_to(
            &mut std::io::Cursor::new(&mut bytes),
            image::ImageFormat::Png,
        )
        .unwrap();
    bytes
}

#[test]
fn a_normal_mapped_material_gets_mikktspace_tangents_on_its_set() {
    let mut builder = Builder::default();
    let normal = builder.floats(&[0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0], "VEC3", 3);
    let zeros = builder.floats(&[0.0; 6], "VEC2", 2);
    let uv1 = builder.floats(&TRIANGLE_UV, "VEC2", 2);
    let image = builder.view(&png());
    let doc = triangle_file(
        &mut builder,
        json!({"attributes": {"NORMAL": normal, "TEXCOORD_0": zeros, "TEXCOORD_1": uv1}, "material": 0}),
        json!({
            "materials": [{"normalTexture": {"index": 0, "texCoord": 1}}],
            "textures": [{"source": 0}],
            "images": [{"bufferView": image, "mimeType": "image/png"}],
        }),
    );
    let model = parse(&doc).unwrap();
    let mesh = &model.objects[0].mesh;
    // TEXCOORD_1, the set the normal texture names, is the mesh's.
    let uvs: Vec<[f32; 2]> = mesh.vertices.iter().map(|v| v.uv).collect();
    assert_eq!(uvs, [[0.0, 1.0], [1.0, 1.0], [0.0, 0.0]]);
    // u along +X, v along −Y: the analytic tangent is +X with the bitangent −Y = −(n × t).
    for v in &mesh.vertices {
        assert_eq!(v.tangent, [1.0, 0.0, 0.0, -1.0], "{v:?}");
    }
    assert_eq!(model.materials[0].normal_map.as_ref().unwrap().scale, 1.0);
}

#[test]
fn file_tangents_are_kept_in_shadelabs_handedness() {
    let mut builder = Builder::default();
    let normal = builder.floats(&[0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0], "VEC3", 3);
    // glTF: bitangent = w·(n × t) = +Y, up the image.
    let tangent = builder.floats(&[1.0, 0.0, 0.0, 1.0].repeat(3), "VEC4", 4);
    let doc = triangle_file(
        &mut builder,
        json!({"attributes": {"NORMAL": normal, "TANGENT": tangent}}),
        json!({}),
    );
    let mesh = parse(&doc).unwrap().objects[0].mesh.clone();
    for v in &mesh.vertices {
        assert_eq!(v.tangent, [1.0, 0.0, 0.0, -1.0]);
    }
}

#[test]
fn a_primitive_without_a_material_gets_gltfs_default_material() {
    let mut builder = Builder::default();
    let doc = triangle_file(&mut builder, json!({"attributes": {}}), json!({}));
    let model = parse(&doc).unwrap();
    let m = &model.materials[model.objects[0].material];
    assert_eq!(m.brdf, Brdf::CookTorrance);
    assert_eq!(
        (m.diffuse, m.metallic, m.roughness, m.opacity),
        (Vec3::ONE, 1.0, 1.0, 1.0)
    );
    assert_eq!(m.alpha_mode, AlphaMode::Opaque);
    assert!(m.check().is_ok());
}

fn showcase() -> GltfModel {
    load_gltf(&repo().join("assets/gltf/showcase.gltf")).unwrap()
}

fn material<'a>(model: &'a GltfModel, name: &str) -> &'a Material {
    model
        .materials
        .iter()
        .find(|m| m.name.contains(&format!("(`{name}`)")))
        .unwrap_or_else(|| panic!("no material {name}"))
}

#[test]
fn the_showcase_materials_are_the_files() {
    let model = showcase();
    assert_eq!(model.objects.len(), 4);
    let tiles = material(&model, "tiles");
    assert_eq!(tiles.brdf, Brdf::CookTorrance);
    assert_eq!(
        (tiles.metallic, tiles.roughness, tiles.f0),
        (0.2, 0.8, 0.04)
    );
    assert_eq!(tiles.blend, TextureBlend::BaseColor);
    assert_eq!(tiles.ambient, tiles.diffuse);
    let base = tiles.diffuse_map.as_ref().unwrap();
    assert_eq!(base.texture.color_space, ColorSpace::Srgb);
    assert_eq!((base.texture.width, base.texture.height), (16, 16));
    // minFilter LINEAR, wrap CLAMP_TO_EDGE.
    assert_eq!(
        (base.sampling.filter, base.sampling.wrap),
        (Filter::Linear, Wrap::ClampToEdge)
    );
    let mr = tiles.metallic_roughness_map.as_ref().unwrap();
    assert_eq!(mr.texture.color_space, ColorSpace::Linear);
    let normal = tiles.normal_map.as_ref().unwrap();
    assert_eq!(normal.scale, 0.8);
    assert_eq!(normal.map.texture.color_space, ColorSpace::Linear);
    let occlusion = tiles.occlusion_map.as_ref().unwrap();
    assert_eq!(occlusion.strength, 0.5);

    let glow = material(&model, "glow");
    // emissiveFactor × KHR_materials_emissive_strength.
    assert_eq!(glow.emissive, Vec3::new(2.0, 1.0, 0.5));
    assert_eq!(
        glow.emissive_map.as_ref().unwrap().texture.color_space,
        ColorSpace::Srgb
    );

    let leaf = material(&model, "leaf");
    assert_eq!(leaf.alpha_mode, AlphaMode::Mask { cutoff: 0.4 });
    assert!(leaf.double_sided);
    assert!(
        leaf.diffuse_map
            .as_ref()
            .unwrap()
            .texture
            .has_transparency()
    );
    let plastic = material(&model, "plastic");
    assert_eq!(plastic.diffuse, Vec3::new(0.2, 0.3, 0.8));
    assert!(!plastic.double_sided);
    for m in &model.materials {
        m.check().unwrap();
    }
}

#[test]
fn the_showcase_geometry_is_placed_and_shaded_as_the_file_says() {
    let model = showcase();
    let stage = Mat4::from_rotation_translation(
        Quat::from_rotation_y(30f32.to_radians()),
        Vec3::new(0.0, -0.5, 0.0),
    );
    let floor = model
        .objects
        .iter()
        .find(|o| o.name.contains("`floor`"))
        .unwrap();
    assert!(floor.transform.abs_diff_eq(stage, 1e-6));
    // The floor is normal-mapped and has no tangents: MikkTSpace's, u along +X, v along
    // +Z, n = +Y: n × t = −Z, against v, so w = −1.
    for v in &floor.mesh.vertices {
        assert_eq!(v.normal, [0.0, 1.0, 0.0]);
        assert_near(
            Vec3::new(v.tangent[0], v.tangent[1], v.tangent[2]),
            Vec3::X,
            "tangent",
        );
        assert_eq!(v.tangent[3], -1.0);
    }
    // The cube has no normals: flat ones, each its triangle's face normal, one of ±X,
    // ±Y, ±Z.
    let cube = model
        .objects
        .iter()
        .find(|o| o.name.contains("`cube`"))
        .unwrap();
    for t in cube.mesh.indices.chunks_exact(3) {
        let [a, b, c] = [t[0], t[1], t[2]].map(|i| cube.mesh.vertices[i as usize]);
        let [pa, pb, pc] = [a, b, c].map(|v| Vec3::from(v.position));
        let face = (pb - pa).cross(pc - pa).normalize();
        assert!(face.abs().max_element() > 0.999999, "{face}");
        for v in [a, b, c] {
            assert_near(Vec3::from(v.normal), face, "flat normal");
        }
    }
    // Its matrix scales by ½ and moves to (−1, 0.25, 0.5), under the stage.
    let corner = cube.transform.transform_point3(Vec3::splat(0.5));
    assert_near(
        corner,
        stage.transform_point3(Vec3::new(-0.75, 0.5, 0.75)),
        "cube corner",
    );
}

#[test]
fn the_showcase_lights_and_camera_are_placed_by_their_nodes() {
    let model = showcase();
    let stage = Mat4::from_rotation_translation(
        Quat::from_rotation_y(30f32.to_radians()),
        Vec3::new(0.0, -0.5, 0.0),
    );
    assert_eq!(model.lights.len(), 3);
    let LightKind::Point { position } = model.lights[0].kind else {
        panic!("{:?}", model.lights[0])
    };
    assert_near(
        position,
        stage.transform_point3(Vec3::new(0.0, 2.0, 1.0)),
        "bulb",
    );
    assert_eq!(model.lights[0].color, Vec3::new(1.0, 0.9, 0.8));
    assert_eq!(model.lights[0].intensity, 20.0);
    let a = model.lights[0].attenuation;
    assert_eq!((a.k0, a.k1, a.k2), (0.0, 0.0, 1.0), "glTF's inverse square");
    let LightKind::Spot {
        direction,
        cutoff_degrees,
        exponent,
        ..
    } = model.lights[1].kind
    else {
        panic!("{:?}", model.lights[1])
    };
    // Turned −90° about X, −Z points down.
    assert_near(direction, Vec3::NEG_Y, "spot direction");
    assert!((cutoff_degrees - 0.5f32.to_degrees()).abs() < 1e-4);
    assert!((0.35f32.cos().powf(exponent) - 0.5).abs() < 1e-4);
    let LightKind::Directional { direction } = model.lights[2].kind else {
        panic!("{:?}", model.lights[2])
    };
    let expected =
        stage.transform_vector3(Quat::from_rotation_x(-45f32.to_radians()) * Vec3::NEG_Z);
    assert_near(direction, expected, "sun direction");
    assert_eq!(
        model.lights[2].attenuation.k0, 1.0,
        "no falloff at infinity"
    );
    for light in &model.lights {
        light.check().unwrap();
    }

    let camera = model.camera.unwrap();
    assert_near(camera.position, Vec3::new(0.0, 1.5, 5.0), "camera position");
    let turn = Quat::from_rotation_x(-15f32.to_radians());
    assert_near(camera.forward, turn * Vec3::NEG_Z, "camera forward");
    assert_near(camera.up, turn * Vec3::Y, "camera up");
    assert!((camera.fov_y_degrees - 0.7f32.to_degrees()).abs() < 1e-4);
    assert_eq!((camera.near, camera.far), (0.1, Some(50.0)));
}

#[test]
fn a_scene_file_takes_the_files_lights_and_camera_unless_it_has_its_own() {
    let dir = repo().join("assets/gltf");
    let scene = Scene::from_toml(
        "[[mesh]]\nfile = \"showcase.gltf\"\ntranslate = [0.0, 10.0, 0.0]\n",
        dir.join("scene.toml"),
    )
    .unwrap();
    let lights = scene.lights.as_ref().unwrap();
    assert_eq!(lights.len(), 3);
    let LightKind::Point { position } = lights[0].kind else {
        panic!()
    };
    assert!(
        (position.y - (10.0 - 0.5 + 2.0)).abs() < 1e-5,
        "moved with the mesh: {position}"
    );
    let camera = scene.camera.unwrap();
    assert_near(
        camera.position,
        Vec3::new(0.0, 11.5, 5.0),
        "camera moved with the mesh",
    );
    assert_eq!(scene.objects.len(), 4);
    scene.check().unwrap();

    let scene = Scene::from_toml(
        "[camera]\nposition = [0.0, 0.0, 9.0]\ntarget = [0.0, 0.0, 0.0]\n\
         [[light]]\ntype = \"point\"\nposition = [1.0, 2.0, 3.0]\n\
         [material.clay]\nbrdf = \"lambert\"\n\
         [[mesh]]\nfile = \"showcase.gltf\"\nmaterial = \"clay\"\n",
        dir.join("scene.toml"),
    )
    .unwrap();
    assert_eq!(scene.lights.as_ref().unwrap().len(), 1);
    assert_eq!(scene.camera.unwrap().position, Vec3::new(0.0, 0.0, 9.0));
    // The named material replaces the file's.
    assert!(
        scene
            .objects
            .iter()
            .all(|o| scene.materials[o.material].name == "clay")
    );
}

#[test]
fn mesh_flag_swaps_in_a_glb_keeping_the_scenes_lights() {
    let glb = repo().join("assets/gltf/crate.glb");
    let scene = Scene::default_scene()
        .unwrap()
        .with_mesh_file(glb.to_str().unwrap())
        .unwrap();
    assert_eq!(scene.objects.len(), 2);
    assert_eq!(
        scene.lights.as_ref().unwrap().len(),
        3,
        "the default scene's"
    );
    let wood = &scene.materials[scene.objects[0].material];
    assert!(wood.name.contains("`wood`"), "{}", wood.name);
    let checker = wood.diffuse_map.as_ref().unwrap();
    assert_eq!((checker.texture.width, checker.texture.height), (256, 256));
    scene.check().unwrap();
    // A scene without lights takes the file's (none here: the key light stays).
    let bare = Scene {
        lights: None,
        ..Scene::default()
    };
    assert!(
        bare.with_mesh_file(glb.to_str().unwrap())
            .unwrap()
            .lights
            .is_none()
    );
}

#[test]
fn the_crate_glb_has_the_objs_vertices() {
    let glb = load_gltf(&repo().join("assets/gltf/crate.glb")).unwrap();
    let obj =
        shadelab::scene::obj::load_obj_model(&repo().join("assets/models/crate.obj")).unwrap();
    let key = |v: &shadelab::scene::Vertex| format!("{:?}", (v.position, v.normal, v.uv));
    let mut from_glb: Vec<String> = glb
        .objects
        .iter()
        .flat_map(|o| o.mesh.vertices.iter().map(key).collect::<Vec<_>>())
        .collect();
    let mut from_obj: Vec<String> = obj
        .parts
        .iter()
        .flat_map(|p| p.mesh.vertices.iter().map(key).collect::<Vec<_>>())
        .collect();
    from_glb.sort();
    from_obj.sort();
    from_glb.dedup();
    from_obj.dedup();
    assert_eq!(from_glb, from_obj);
}

#[test]
fn modes_other_than_triangles_are_refused_naming_the_primitive() {
    let mut builder = Builder::default();
    let doc = triangle_file(
        &mut builder,
        json!({"attributes": {}, "mode": 1}),
        json!({}),
    );
    let err = refused(&doc);
    assert!(
        err.contains(
            "test.gltf: mesh 0 (`tri`) primitive 0: mode LINES is not drawn; only TRIANGLES, \
             TRIANGLE_STRIP and TRIANGLE_FAN"
        ),
        "{err}"
    );
}

#[test]
fn broken_buffers_and_accessors_are_refused_clearly() {
    // A buffer shorter than its byteLength.
    let mut builder = Builder::default();
    let mut doc = triangle_file(&mut builder, json!({"attributes": {}}), json!({}));
    doc["buffers"][0]["byteLength"] = json!(1000);
    doc["bufferViews"][0]["byteLength"] = json!(1000);
    let err = refused(&doc);
    assert!(
        err.contains("buffer 0 declares 1000 bytes (`byteLength`) but holds 36"),
        "{err}"
    );

    // A view past the end of its buffer.
    let mut doc = triangle_file(
        &mut Builder::default(),
        json!({"attributes": {}}),
        json!({}),
    );
    doc["bufferViews"][0]["byteOffset"] = json!(30);
    let err = refused(&doc);
    assert!(
        err.contains("buffer view 0") && err.contains("past the end of its buffer"),
        "{err}"
    );

    // An accessor past the end of its view, and an absurd count.
    for count in [4u64, 1 << 40, u64::MAX / 2] {
        let mut doc = triangle_file(
            &mut Builder::default(),
            json!({"attributes": {}}),
            json!({}),
        );
        doc["accessors"][0]["count"] = json!(count);
        let err = refused(&doc);
        assert!(
            err.contains("attribute POSITION (accessor 0)") && err.contains("reaches past the end"),
            "{count}: {err}"
        );
    }

    // A stride so large the offsets overflow.
    let mut doc = triangle_file(
        &mut Builder::default(),
        json!({"attributes": {}}),
        json!({}),
    );
    doc["bufferViews"][0]["byteStride"] = json!(252);
    doc["accessors"][0]["count"] = json!(u64::MAX / 4);
    assert!(refused(&doc).contains("reaches past the end"));

    // An index past the vertices.
    let mut builder = Builder::default();
    let indices = builder.accessor(&[0, 1, 7], 5121, 3, "SCALAR");
    let doc = triangle_file(
        &mut builder,
        json!({"attributes": {}, "indices": indices}),
        json!({}),
    );
    let err = refused(&doc);
    assert!(
        err.contains("primitive 0: triangle 0 refers to vertex 7"),
        "{err}"
    );

    // Attributes that disagree on the vertex count, and one of the wrong type.
    let mut builder = Builder::default();
    let normal = builder.floats(&[0.0, 0.0, 1.0], "VEC3", 3);
    let doc = triangle_file(
        &mut builder,
        json!({"attributes": {"NORMAL": normal}}),
        json!({}),
    );
    assert!(refused(&doc).contains("attribute NORMAL has 1 elements, POSITION 3"));
    let mut builder = Builder::default();
    let normal = builder.floats(&[0.0; 6], "VEC2", 2);
    let doc = triangle_file(
        &mut builder,
        json!({"attributes": {"NORMAL": normal}}),
        json!({}),
    );
    assert!(refused(&doc).contains("3 components are expected"));

    // A sparse accessor.
    let mut doc = triangle_file(
        &mut Builder::default(),
        json!({"attributes": {}}),
        json!({}),
    );
    doc["accessors"][0]["sparse"] = json!({"count": 1, "indices": {"bufferView": 0, "componentType": 5121}, "values": {"bufferView": 0}});
    assert!(refused(&doc).contains("sparse accessors are not read"));

    // Bad base64, and a missing external buffer.
    let mut doc = triangle_file(
        &mut Builder::default(),
        json!({"attributes": {}}),
        json!({}),
    );
    doc["buffers"][0]["uri"] = json!("data:application/octet-stream;base64,@@@");
    assert!(refused(&doc).contains("buffer 0: a `data:` URI that is not valid base64"));
    doc["buffers"][0]["uri"] = json!("missing%20file.bin");
    let err = refused(&doc);
    assert!(
        err.contains("buffer 0: missing file.bin: no file missing file.bin"),
        "{err}"
    );
    doc["buffers"][0]["uri"] = json!("https://example.com/a.bin");
    assert!(refused(&doc).contains("not `https:`"));
}

#[test]
fn unsupported_files_are_refused_clearly() {
    let mut doc = triangle_file(
        &mut Builder::default(),
        json!({"attributes": {}}),
        json!({}),
    );
    doc["extensionsRequired"] = json!(["KHR_draco_mesh_compression"]);
    doc["extensionsUsed"] = json!(["KHR_draco_mesh_compression"]);
    let err = refused(&doc);
    assert!(
        err.contains(
            "requires the extension(s) KHR_draco_mesh_compression, which shadelab does not support"
        ),
        "{err}"
    );
    // A required extension shadelab supports is fine.
    doc["extensionsRequired"] = json!(["KHR_mesh_quantization"]);
    doc["extensionsUsed"] = json!(["KHR_mesh_quantization"]);
    parse(&doc).unwrap();

    // A cycle in the node hierarchy.
    let mut doc = triangle_file(
        &mut Builder::default(),
        json!({"attributes": {}}),
        json!({}),
    );
    doc["nodes"] = json!([{"mesh": 0, "children": [1]}, {"children": [0]}]);
    assert!(refused(&doc).contains("node 0 is reached twice in scene 0"));

    // No scene, and an index out of range (the gltf crate's validation).
    let mut doc = triangle_file(
        &mut Builder::default(),
        json!({"attributes": {}}),
        json!({}),
    );
    doc.as_object_mut().unwrap().remove("scenes");
    assert!(refused(&doc).contains("the file has no scene to draw"));
    let mut doc = triangle_file(
        &mut Builder::default(),
        json!({"attributes": {}}),
        json!({}),
    );
    doc["nodes"][0]["mesh"] = json!(5);
    let err = refused(&doc);
    assert!(
        err.contains("test.gltf: invalid glTF: nodes[0].mesh: Index out of bounds"),
        "{err}"
    );
    // A POSITION accessor that does not exist (the gltf crate's validation would panic).
    let mut doc = triangle_file(
        &mut Builder::default(),
        json!({"attributes": {}}),
        json!({}),
    );
    doc["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = json!(9);
    let err = refused(&doc);
    assert!(
        err.contains(
            "mesh 0 (`tri`) primitive 0: its POSITION is accessor 9, which does not exist"
        ),
        "{err}"
    );

    // A texture image that is not an image.
    let mut builder = Builder::default();
    let image = builder.view(b"not a png");
    let doc = triangle_file(
        &mut builder,
        json!({"attributes": {}, "material": 0}),
        json!({
            "materials": [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}],
            "textures": [{"source": 0}],
            "images": [{"bufferView": image, "mimeType": "image/png"}],
        }),
    );
    let err = refused(&doc);
    assert!(err.contains("image 0.png"), "{err}");
    // An image in a buffer view without a MIME type (the gltf crate would panic).
    let mut doc = doc.clone();
    doc["images"][0].as_object_mut().unwrap().remove("mimeType");
    let _ = parse(&doc);
    // A camera whose type names the projection it lacks (the gltf crate would panic).
    let mut doc = triangle_file(
        &mut Builder::default(),
        json!({"attributes": {}}),
        json!({}),
    );
    doc["cameras"] = json!([{"type": "perspective", "orthographic": {"xmag": 1.0, "ymag": 1.0, "zfar": 2.0, "znear": 1.0}}]);
    doc["nodes"] = json!([{"mesh": 0, "camera": 0}]);
    assert!(parse(&doc).unwrap().camera.is_none());
}

#[test]
fn no_input_panics_truncated_or_corrupted() {
    let glb = std::fs::read(repo().join("assets/gltf/crate.glb")).unwrap();
    let read = |p: &Path, l: u64| no_files(p, l);
    let path = Path::new("crate.glb");
    parse_gltf(&glb, path, &read).unwrap();
    for cut in (0..glb.len()).step_by(7) {
        assert!(
            parse_gltf(&glb[..cut], path, &read).is_err(),
            "cut at {cut}"
        );
    }
    // Every byte of the header and the chunk headers, and a sample of the rest, flipped.
    let mut corrupted = glb.clone();
    for i in (0..40).chain((40..glb.len()).step_by(13)) {
        for value in [0x00, 0xff, 0x7f] {
            let old = corrupted[i];
            corrupted[i] = value;
            let _ = parse_gltf(&corrupted, path, &read);
            corrupted[i] = old;
        }
    }
    // Garbage, JSON that is not glTF, a GLB header that declares less than itself.
    for bytes in [
        &b""[..],
        b"{",
        b"[]",
        b"{\"asset\":{\"version\":\"2.0\"}}",
        b"glTF\x02\0\0\0\x04\0\0\0",
    ] {
        assert!(parse_gltf(bytes, path, &read).is_err());
    }
    let err = parse_gltf(b"glTF\x02\0\0\0\x04\0\0\0", path, &read)
        .unwrap_err()
        .to_string();
    assert!(err.contains("not a valid GLB file"), "{err}");
}

/// The crate drawn with the glTF file's own (untextured) material and with the OBJ
/// file under the same material written in the scene file: one picture.
#[test]
fn a_gltf_material_renders_as_the_same_scene_written_as_obj_and_toml() {
    let stage = "[image]\nwidth = 96\nheight = 96\nmsaa = 1\n\
                 [camera]\nposition = [1.6, 1.3, 2.2]\ntarget = [0.0, 0.0, 0.0]\n\
                 [[light]]\ntype = \"point\"\nposition = [2.0, 3.0, 2.0]\nintensity = 2.0\n\
                 [[light]]\ntype = \"directional\"\ndirection = [-0.4, -0.5, -1.0]\n";
    let gltf = Scene::from_toml(
        &format!("{stage}[[mesh]]\nfile = \"gltf/plain-crate.gltf\"\n"),
        repo().join("assets/scene.toml"),
    )
    .unwrap();
    let obj = Scene::from_toml(
        &format!(
            "{stage}[material.copper]\nbrdf = \"cook-torrance\"\nbase_color = [0.95, 0.64, 0.54]\n\
             ambient = [0.95, 0.64, 0.54]\nmetallic = 1.0\nroughness = 0.4\nalpha_mode = \"opaque\"\n\
             [[mesh]]\nfile = \"models/crate.obj\"\nmaterial = \"copper\"\n"
        ),
        repo().join("assets/scene.toml"),
    )
    .unwrap();
    let mut gpu = common::gpu();
    let on_gpu = (
        gpu.render(&gltf, PixelFormat::Srgb8),
        gpu.render(&obj, PixelFormat::Srgb8),
    );
    let on_cpu = (
        shadelab::reference::render(&gltf, PixelFormat::Srgb8).unwrap(),
        shadelab::reference::render(&obj, PixelFormat::Srgb8).unwrap(),
    );
    for (backend, (a, b)) in [("gpu", on_gpu), ("cpu", on_cpu)] {
        let mut worst = 0u8;
        let mut lit = 0;
        for y in 0..a.height() {
            for x in 0..a.width() {
                let (pa, pb) = (a.srgb8(x, y), b.srgb8(x, y));
                worst = worst.max((0..3).map(|c| pa[c].abs_diff(pb[c])).max().unwrap());
                lit += usize::from(pa[0] > 40);
            }
        }
        assert!(
            lit > 500,
            "{backend}: the crate is in the picture ({lit} pixels)"
        );
        assert!(
            worst <= 1,
            "{backend}: differ by {worst} codes: {}",
            common::save_failure(&format!("gltf-vs-obj-{backend}"), &a, Some(&b))
        );
    }
}

/// Every map of the glTF material model, from the files, on the GPU as the CPU
/// reference draws them: the showcase (normal, emissive, occlusion and
/// metallic-roughness maps, an alpha cutout, KHR_lights_punctual lights) and the crate
/// (its base colour texture, trilinearly filtered), 8-bit, every pixel. Bounds: at most
/// `worst` codes apart, and no more than `spread` of the pixels more than one code
/// apart (seen: the showcase within 1 code everywhere; the crate 45 of 6,912 pixels up
/// to 4 codes, where its checker's edges are filtered with the GPU's 8-bit weights).
#[test]
fn the_files_maps_draw_on_the_gpu_as_the_cpu_reference_draws_them() {
    let mut gpu = common::gpu();
    for (scene_file, worst_allowed, spread) in [
        ("assets/gltf/showcase.toml", 2u8, 0.005),
        ("assets/gallery/gltf-crate.toml", 6, 0.015),
    ] {
        let mut scene = Scene::load(repo().join(scene_file)).unwrap();
        scene.image.width = 96;
        scene.image.height = 72;
        scene.image.msaa = 1;
        let a = gpu.render(&scene, PixelFormat::Srgb8);
        let b = shadelab::reference::render(&scene, PixelFormat::Srgb8).unwrap();
        let (mut worst, mut apart) = (0u8, 0usize);
        for y in 0..a.height() {
            for x in 0..a.width() {
                let (pa, pb) = (a.srgb8(x, y), b.srgb8(x, y));
                let d = (0..3).map(|c| pa[c].abs_diff(pb[c])).max().unwrap();
                worst = worst.max(d);
                apart += usize::from(d > 1);
            }
        }
        let share = apart as f32 / (a.width() * a.height()) as f32;
        assert!(
            worst <= worst_allowed && share <= spread,
            "{scene_file}: up to {worst} codes apart, {apart} pixels more than one; {}",
            common::save_failure(
                &format!("gltf-{}", scene_file.replace('/', "-")),
                &a,
                Some(&b)
            )
        );
    }
    gpu.assert_clean();
}

/// A quad facing the eye whose glTF material has a normal map of one tilted texel (its
/// image in a buffer view, no tangents in the file: MikkTSpace makes them): both
/// backends show, in the normal view, the texel's normal in the quad's frame — red
/// along +X (increasing u), green up the picture (glTF's "green up"), blue towards
/// the eye — which a wrong tangent handedness would turn upside down.
#[test]
fn a_gltf_normal_map_of_one_tilt_shows_the_tilted_normal() {
    let texel = [150u8, 200, 220, 255];
    let mut png = Vec::new();
    image::RgbaImage::from_pixel(4, 4, image::Rgba(texel))
        .write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .unwrap();
    let mut builder = Builder::default();
    let position = builder.floats(
        &[
            -1.0, -1.0, 0.0, 1.0, -1.0, 0.0, 1.0, 1.0, 0.0, -1.0, 1.0, 0.0,
        ],
        "VEC3",
        3,
    );
    let normal = builder.floats(&[0.0, 0.0, 1.0].repeat(4), "VEC3", 3);
    // glTF's texture coordinates start at the top left.
    let uv = builder.floats(&[0.0, 1.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0], "VEC2", 2);
    let indices: Vec<u8> = [0u16, 1, 2, 0, 2, 3]
        .iter()
        .flat_map(|i| i.to_le_bytes())
        .collect();
    let indices = builder.accessor(&indices, 5123, 6, "SCALAR");
    let image_view = builder.view(&png);
    let doc = builder.document(json!({
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"name": "quad", "primitives": [{
            "attributes": {"POSITION": position, "NORMAL": normal, "TEXCOORD_0": uv},
            "indices": indices,
            "material": 0,
        }]}],
        "materials": [{"name": "tilted", "normalTexture": {"index": 0}}],
        "textures": [{"source": 0}],
        "images": [{"bufferView": image_view, "mimeType": "image/png"}],
    }));
    let dir = std::env::temp_dir().join(format!("shadelab-gltf-tilt-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("quad.gltf"), doc.to_string()).unwrap();
    let scene = Scene::from_toml(
        "[image]\nwidth = 16\nheight = 16\nmsaa = 1\ncomponent = \"normal\"\n\
         [camera]\nposition = [0.0, 0.0, 2.7474774]\ntarget = [0.0, 0.0, 0.0]\nfov = 40\n\
         [[mesh]]\nfile = \"quad.gltf\"\n",
        dir.join("scene.toml"),
    )
    .unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    let unit = |q: u8| 2.0 * f32::from(q) / 255.0 - 1.0;
    let want = Vec3::splat(0.5)
        + 0.5 * Vec3::new(unit(texel[0]), unit(texel[1]), unit(texel[2])).normalize();
    let mut gpu = common::gpu();
    for (backend, image) in [
        ("gpu", gpu.render(&scene, PixelFormat::LinearF32)),
        (
            "cpu",
            shadelab::reference::render(&scene, PixelFormat::LinearF32).unwrap(),
        ),
    ] {
        for (x, y) in [(3, 3), (8, 8), (12, 5)] {
            let shown = Vec3::from_slice(&image.linear(x, y)[..3]);
            assert!(
                (shown - want).abs().max_element() < 1e-3,
                "{backend} ({x}, {y}): {shown} ≠ {want}; {}",
                common::save_failure(&format!("gltf-tilt-{backend}"), &image, None)
            );
        }
    }
    gpu.assert_clean();
}

/// `render --mesh` and `bench --mesh` take a glTF file as they take an OBJ; a broken
/// one fails the command with its message, not a panic.
#[test]
fn the_commands_draw_and_measure_gltf_files() {
    let dir = common::cli::scratch("gltf-commands");
    let showcase = repo().join("assets/gltf/showcase.gltf");
    let out = dir.join("showcase.png");
    let output = common::cli::shadelab(
        &dir,
        &[
            "render",
            "--mesh",
            showcase.to_str().unwrap(),
            "--size",
            "48x32",
            "--backend",
            "cpu",
            "-o",
            out.to_str().unwrap(),
        ],
    );
    assert!(output.status.success(), "{}", common::cli::stderr(&output));
    assert_eq!(image::open(&out).unwrap().width(), 48);

    let glb = repo().join("assets/gltf/crate.glb");
    let output = common::cli::shadelab(
        &dir,
        &[
            "bench",
            "-b",
            "shading",
            "--mesh",
            glb.to_str().unwrap(),
            "--frames",
            "2",
            "--warmup",
            "1",
            "--size",
            "32x32",
            "--no-floor",
        ],
    );
    assert!(output.status.success(), "{}", common::cli::stderr(&output));
    assert!(
        common::cli::stdout(&output).contains("mesh"),
        "{}",
        common::cli::stdout(&output)
    );

    let broken = dir.join("broken.glb");
    std::fs::write(&broken, b"glTF\x02\0\0\0\x04\0\0\0").unwrap();
    let output = common::cli::shadelab(
        &dir,
        &[
            "render",
            "--mesh",
            broken.to_str().unwrap(),
            "--backend",
            "cpu",
            "-o",
            "x.png",
        ],
    );
    let stderr = common::cli::stderr(&output);
    assert!(!output.status.success());
    assert!(
        stderr.contains("broken.glb: not a valid GLB file") && !stderr.contains("panicked"),
        "{stderr}"
    );
}
