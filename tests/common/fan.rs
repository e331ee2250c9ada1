//! A cone's side as one fan of triangles round its apex (0, 0, 1), as OBJ text: every
//! face at the apex has a normal of its own, leaning 45° out. Shared by the tests and
//! the CPU benchmarks (`benches/cpu.rs` includes this file).

/// The fan of `faces` triangles.
pub fn fan_obj(faces: usize) -> String {
    let mut text = String::from("v 0 0 1\n");
    for i in 0..faces {
        let a = std::f64::consts::TAU * i as f64 / faces as f64;
        text.push_str(&format!("v {} {} 0\n", a.cos(), a.sin()));
    }
    for i in 0..faces {
        text.push_str(&format!("f 1 {} {}\n", i + 2, (i + 1) % faces + 2));
    }
    text
}
