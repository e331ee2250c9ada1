//! Vertex normals (averaged, or cloned at sharp edges) on the lecture's examples, a
//! cube and a cylinder, and subdivision as the cure for Gouraud's missed highlight.

mod common;

use std::path::Path;

use glam::Vec3;
use shadelab::scene::obj::parse_obj;
use shadelab::scene::{Mesh, Normals, Shape};

/// A cube as OBJ files usually hold it: eight shared corners, six quads, no normals.
const CUBE_OBJ: &str = "v -1 -1 -1\nv 1 -1 -1\nv 1 1 -1\nv -1 1 -1\nv -1 -1 1\nv 1 -1 1\nv 1 1 1\nv -1 1 1\n\
f 1 4 3 2\nf 5 6 7 8\nf 1 5 8 4\nf 2 3 7 6\nf 4 8 7 3\nf 1 2 6 5\n";

fn normals_at(mesh: &Mesh, position: Vec3) -> Vec<Vec3> {
    let mut found: Vec<Vec3> = Vec::new();
    for v in &mesh.vertices {
        let n = Vec3::from(v.normal);
        if Vec3::from(v.position) == position && !found.iter().any(|m| (*m - n).length() < 1e-6) {
            found.push(n);
        }
    }
    found
}

#[test]
fn a_cube_of_shared_corners_is_smooth_until_its_edges_are_creased() {
    let smooth = parse_obj(CUBE_OBJ.as_bytes(), Path::new("cube.obj")).unwrap();
    // No normals in the file: averaged at each corner, with equal weight for the three
    // faces (by angle, so the quads' triangulation does not tilt it): the diagonal.
    assert_eq!(smooth.vertices.len(), 8);
    assert_eq!(smooth.normals_per_position(), vec![1; 8]);
    for v in &smooth.vertices {
        let expected = Vec3::from(v.position).normalize();
        assert!((Vec3::from(v.normal) - expected).length() < 1e-6, "{:?}", v);
    }
    // A crease below 90°: every edge of the cube is sharper, so each corner is cloned
    // into three vertices, one per face, each with that face's normal.
    for mode in [Normals::Crease(30.0), Normals::Crease(89.0), Normals::Faces] {
        let mut sharp = smooth.clone();
        sharp.recompute_normals(mode);
        assert_eq!(sharp.vertices.len(), 24, "{mode}");
        assert_eq!(sharp.normals_per_position(), vec![3; 8], "{mode}");
        let corner = normals_at(&sharp, Vec3::ONE);
        for axis in [Vec3::X, Vec3::Y, Vec3::Z] {
            assert!(
                corner.iter().any(|n| (*n - axis).length() < 1e-6),
                "{mode}: {corner:?}"
            );
        }
    }
    // Above 90° the edges count as smooth again.
    let mut again = smooth.clone();
    again.recompute_normals(Normals::Crease(91.0));
    assert_eq!(again.vertices.len(), 8);
}

#[test]
fn a_cylinder_keeps_one_normal_for_its_side_and_another_for_its_ends() {
    let segments = 12;
    let cylinder = Shape::Cylinder {
        radius: 1.0,
        height: 2.0,
        segments,
        caps: true,
    }
    .mesh();
    // As built: the rim's positions carry two normals (the lecture's vertex D), the
    // cap centres and the seam one each.
    let rim = Vec3::new(0.0, 1.0, 1.0);
    let normals = normals_at(&cylinder, rim);
    assert_eq!(normals.len(), 2, "{normals:?}");
    assert!(normals.iter().any(|n| (*n - Vec3::Z).length() < 1e-6));
    assert!(normals.iter().any(|n| (*n - Vec3::Y).length() < 1e-6));
    assert_eq!(
        normals_at(&cylinder, Vec3::new(0.0, 1.0, 0.0)),
        vec![Vec3::Y]
    );

    // Averaged everywhere: the rim's side and cap corners get one normal between the
    // side's and the end's. Each face counts by the angle it makes at the rim: the two
    // side facets 90° each, their normals 15° either side of +Z (12 segments), and the
    // cap's two fan triangles 75° each, facing +Y.
    let mut smooth = cylinder.clone();
    smooth.recompute_normals(Normals::Smooth);
    let averaged = normals_at(&smooth, rim);
    assert_eq!(averaged.len(), 1, "{averaged:?}");
    let (side, cap) = (
        std::f32::consts::PI * 15f32.to_radians().cos(),
        150f32.to_radians(),
    );
    let expected = Vec3::new(0.0, cap, side).normalize();
    assert!(
        (averaged[0] - expected).length() < 1e-5,
        "{averaged:?} != {expected}"
    );
    // Along the side the facets meet at 30°: a crease of 45° keeps them smooth while
    // the 90° rim is cloned again.
    let mut creased = smooth.clone();
    creased.recompute_normals(Normals::Crease(45.0));
    assert_eq!(normals_at(&creased, rim).len(), 2);
    let side = normals_at(&creased, Vec3::new(0.0, 0.0, 1.0));
    assert_eq!(side.len(), 0, "no vertex is half-way down the side");
    let count = |m: &Mesh| m.normals_per_position().iter().filter(|&&c| c == 2).count();
    assert_eq!(
        count(&creased),
        2 * segments as usize,
        "every rim position, top and bottom"
    );
    // A crease below the facets' 30° makes the side faceted too.
    let mut faceted = smooth.clone();
    faceted.recompute_normals(Normals::Crease(20.0));
    assert!(normals_at(&faceted, Vec3::new(0.0, -1.0, 1.0)).len() == 3);
}

#[test]
fn a_fans_centre_is_creased_face_by_face_however_many_faces_meet_there() {
    // A cone's side as one fan of 360 faces round its apex: far more than a vertex
    // usually joins, so the crease test there goes through the tree of normals.
    let faces = 360;
    let text = common::fan::fan_obj(faces);
    let mut mesh = parse_obj(text.as_bytes(), Path::new("fan.obj")).unwrap();
    mesh.recompute_normals(Normals::Crease(30.0));
    // Each apex corner, worked out here face by face: the angle-weighted average of the
    // normals of the faces within 30° of its own.
    let apex = Vec3::Z;
    let triangles: Vec<[Vec3; 3]> = mesh
        .indices
        .chunks_exact(3)
        .map(|t| [0, 1, 2].map(|k| Vec3::from(mesh.vertices[t[k] as usize].position)))
        .collect();
    let normal = |[a, b, c]: [Vec3; 3]| (b - a).cross(c - a).normalize();
    let angle_at_apex = |t: [Vec3; 3]| {
        let k = t.iter().position(|p| *p == apex).unwrap();
        let (e1, e2) = (t[(k + 1) % 3] - apex, t[(k + 2) % 3] - apex);
        e1.normalize().dot(e2.normalize()).acos()
    };
    let min_cos = 30f32.to_radians().cos();
    let mut checked = 0;
    for (t, corners) in triangles.iter().zip(mesh.indices.chunks_exact(3)) {
        let own = normal(*t);
        let expected: Vec3 = triangles
            .iter()
            .filter(|other| normal(**other).dot(own) >= min_cos)
            .map(|other| normal(*other) * angle_at_apex(*other))
            .sum::<Vec3>()
            .normalize();
        let k = t.iter().position(|p| *p == apex).unwrap();
        let got = Vec3::from(mesh.vertices[corners[k] as usize].normal);
        assert!((got - expected).length() < 1e-5, "{got} against {expected}");
        checked += 1;
    }
    assert_eq!(checked, faces);
    // Each face sees only its neighbours within the crease (about 85 of the 360: their
    // normals lean 45° out), so the apex keeps a normal per face, not one for all.
    assert_eq!(normals_at(&mesh, apex).len(), faces);
}

#[test]
fn normals_modes_parse() {
    assert_eq!("smooth".parse(), Ok(Normals::Smooth));
    assert_eq!("crease=30".parse(), Ok(Normals::Crease(30.0)));
    assert!("crease=200".parse::<Normals>().is_err());
    assert!(
        "sharp"
            .parse::<Normals>()
            .unwrap_err()
            .contains("crease=DEGREES")
    );
}

/// A white quad (an unlit plane of 2 triangles) filling the middle half of a 64×64
/// image, its diagonal from the top left to the bottom right.
fn quad_scene() -> shadelab::Scene {
    use shadelab::scene::{Background, Brdf, Camera, ImageSettings, Material};
    let fov: f32 = 40.0;
    shadelab::Scene {
        image: ImageSettings {
            width: 64,
            height: 64,
            background: Background::Color(Vec3::ZERO),
            msaa: 1,
            wireframe: true,
            ..ImageSettings::default()
        },
        camera: Some(Camera {
            position: Vec3::new(0.0, 0.0, 2.0 / (fov.to_radians() / 2.0).tan()),
            target: Vec3::ZERO,
            up: Vec3::Y,
            fov_y_degrees: fov,
            near: 0.1,
            far: 20.0,
        }),
        ambient_light: Vec3::ONE,
        lights: Some(vec![]),
        materials: vec![Material {
            ambient: Vec3::ONE,
            ..Material::new("white", Brdf::Lambert)
        }],
        objects: vec![common::facing_plane()],
    }
}

#[test]
fn the_wireframe_draws_the_triangle_edges_over_the_picture() {
    use shadelab::render::WireframeMethod;
    for method in [WireframeMethod::Lines, WireframeMethod::Barycentric] {
        let mut gpu = common::gpu_with(shadelab::RendererOptions {
            wireframe: method,
            ..common::test_options()
        });
        let scene = quad_scene();
        let image = gpu.render(&scene, shadelab::PixelFormat::LinearF32);
        // The quad covers pixels 16..48; its diagonal runs through (x, x). Its border
        // lies on pixel boundaries, so a line along it may take the row (or column)
        // on either side.
        let dark = |x: u32, y: u32| image.linear(x, y)[0] < 0.5;
        let (mut on_edges, mut inside) = (0, 0);
        for i in 18..46 {
            on_edges += usize::from(dark(i, i))
                + usize::from(dark(i, 16) || dark(i, 15))
                + usize::from(dark(16, i) || dark(15, i));
            // Well away from every edge: the white surface.
            if i > 24 && i < 40 {
                assert!(
                    !dark(i, (i + 12).min(44)) || (i + 12) > 44,
                    "{method:?}: ({i}, {}) is dark",
                    i + 12
                );
                inside += usize::from(!dark(i + 6, i - 6));
            }
        }
        assert!(
            on_edges >= 3 * 28 * 9 / 10,
            "{method:?}: only {on_edges} of 84 edge pixels are dark"
        );
        assert!(
            inside >= 14,
            "{method:?}: the surface between the edges is dark"
        );
        let without = {
            let mut plain = scene.clone();
            plain.image.wireframe = false;
            gpu.render(&plain, shadelab::PixelFormat::LinearF32)
        };
        assert!(
            without.linear(30, 30)[0] > 0.9,
            "no edges without the wireframe"
        );
    }
}

#[test]
fn subdividing_a_large_quad_brings_back_the_highlight_gouraud_misses() {
    use shadelab::scene::{
        Background, Brdf, Camera, ImageSettings, Light, LightKind, Material, Shading,
    };
    // The lecture's question: a large polygon, one light just above its centre. Its
    // vertices, far from the light, get almost no specular light, so Gouraud shading
    // draws no highlight; more vertices near the light bring it back.
    let peak = |segments: u32, shading: Shading| {
        let scene = shadelab::Scene {
            image: ImageSettings {
                width: 64,
                height: 64,
                background: Background::Color(Vec3::ZERO),
                msaa: 1,
                ..ImageSettings::default()
            },
            camera: Some(Camera {
                position: Vec3::new(0.0, 6.0, 0.01),
                target: Vec3::ZERO,
                up: Vec3::Y,
                fov_y_degrees: 60.0,
                near: 0.1,
                far: 20.0,
            }),
            ambient_light: Vec3::ZERO,
            lights: Some(vec![Light::new(LightKind::Point {
                position: Vec3::new(0.0, 0.5, 0.0),
            })]),
            materials: vec![Material {
                diffuse: Vec3::ZERO,
                specular: Vec3::ONE,
                shininess: 50.0,
                shading,
                ..Material::new("glossy", Brdf::BlinnPhong)
            }],
            objects: vec![shadelab::scene::SceneObject {
                name: "quad".into(),
                mesh: std::sync::Arc::new(
                    Shape::Plane {
                        size: 6.0,
                        segments,
                    }
                    .mesh(),
                ),
                transform: glam::Mat4::IDENTITY,
                material: 0,
            }],
        };
        let image = common::gpu().render(&scene, shadelab::PixelFormat::LinearF32);
        (0..64)
            .flat_map(|y| (0..64).map(move |x| (x, y)))
            .map(|(x, y)| image.linear(x, y)[0])
            .fold(0.0, f32::max)
    };
    // Odd subdivisions, so that no vertex sits exactly under the light (one that did
    // would show the highlight at its full height at once).
    let phong = peak(1, Shading::Phong);
    let levels = [1, 3, 5, 9, 17, 33];
    let gouraud: Vec<f32> = levels.iter().map(|&n| peak(n, Shading::Gouraud)).collect();
    eprintln!("Phong peak {phong}; Gouraud peaks by subdivision {levels:?}: {gouraud:?}");
    assert!(
        phong > 0.8,
        "per-fragment shading shows the highlight ({phong})"
    );
    assert!(
        gouraud[0] < 0.01 * phong,
        "one quad: the highlight is missed ({})",
        gouraud[0]
    );
    assert!(
        gouraud.windows(2).all(|w| w[1] > w[0]),
        "the peak grows with subdivision: {gouraud:?}"
    );
    assert!(
        gouraud[5] > 0.7 * phong,
        "33×33 quads recover the highlight ({} of {phong})",
        gouraud[5]
    );
}
