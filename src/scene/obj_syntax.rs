//! The statements of OBJ and MTL files checked line by line before tobj reads them.
//! tobj names no line in its errors, drops some statements without a word (a face of
//! two vertices, a normal that is not a number) and panics on others (`Kd 1 0`), so
//! every statement it would read is checked here first, and an error names the file's
//! line. What the format allows and tobj does not read (`Kd 0.5` for a grey, `vt u`
//! without v) is written out in full for it.

use std::borrow::Cow;

use super::error::InvalidValue;

/// What an OBJ file holds, counted while it is checked: what its mesh will take.
#[derive(Debug, Default, Clone, Copy, PartialEq, Eq)]
pub struct ObjCounts {
    /// `v` statements.
    pub positions: u64,
    /// `vt` statements.
    pub texcoords: u64,
    /// `vn` statements.
    pub normals: u64,
    /// `f` statements.
    pub faces: u64,
    /// Their corners, all faces together.
    pub corners: u64,
    /// `p` and `l` statements (which shadelab does not draw).
    pub points_and_lines: u64,
}

impl ObjCounts {
    /// Triangles once every face is a fan of them.
    pub fn triangles(&self) -> u64 {
        self.corners.saturating_sub(2 * self.faces)
    }

    /// An estimate of the memory reading the file takes at its peak: tobj's lists of
    /// coordinates and face corners, its vertices (one per triangle corner at worst)
    /// and their index, and the mesh made of them.
    pub fn bytes(&self) -> u64 {
        let coordinates = 12 * (self.positions + self.normals) + 8 * self.texcoords;
        let faces = 64 * self.faces + 24 * self.corners;
        // tobj's vertex (32 bytes) and its index entry (48), ours (48), two indices.
        let vertices = 3 * self.triangles() * (32 + 48 + 48 + 8);
        coordinates + faces + vertices
    }
}

/// `what` about line `number` (counted from 0), echoing the line cut to a readable
/// length.
fn at(number: usize, line: &str, what: impl std::fmt::Display) -> InvalidValue {
    let echo = crate::text::cut(line.trim(), 80);
    InvalidValue(format!("line {}: `{echo}`: {what}", number + 1))
}

/// Lines rewritten for tobj, kept only when one is: the text as it was otherwise.
struct Rewrites<'a> {
    text: &'a str,
    /// (byte range of the line in `text`, what replaces it)
    edits: Vec<(std::ops::Range<usize>, String)>,
}

impl<'a> Rewrites<'a> {
    fn new(text: &'a str) -> Self {
        Rewrites {
            text,
            edits: Vec::new(),
        }
    }

    fn replace(&mut self, line: &str, with: String) {
        let start = line.as_ptr() as usize - self.text.as_ptr() as usize;
        self.edits.push((start..start + line.len(), with));
    }

    fn finish(self) -> Cow<'a, str> {
        if self.edits.is_empty() {
            return Cow::Borrowed(self.text);
        }
        let mut out = String::with_capacity(self.text.len() + 16 * self.edits.len());
        let mut copied = 0;
        for (range, with) in self.edits {
            out.push_str(&self.text[copied..range.start]);
            out.push_str(&with);
            copied = range.end;
        }
        out.push_str(&self.text[copied..]);
        Cow::Owned(out)
    }
}

/// The numbers after a statement's keyword, or the first word that is not one.
fn numbers<'w>(words: impl Iterator<Item = &'w str>) -> Result<Vec<f32>, String> {
    words
        .map(|w| {
            let x: f32 = w.parse().map_err(|_| format!("`{w}` is not a number"))?;
            if x.is_finite() {
                Ok(x)
            } else {
                Err(format!("`{w}` is not a finite number"))
            }
        })
        .collect()
}

/// Checks every statement of an OBJ file that tobj reads and counts what the file
/// holds; returns the text tobj can read (a `vt u` given its v of 0).
pub fn check_obj(text: &str) -> Result<(Cow<'_, str>, ObjCounts), InvalidValue> {
    let mut counts = ObjCounts::default();
    let mut rewrites = Rewrites::new(text);
    let mut first_point_or_line = None;
    for (number, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        let Some(keyword) = words.next() else {
            continue;
        };
        let fail = |what: String| at(number, line, what);
        match keyword {
            "v" => {
                let xs = numbers(words).map_err(fail)?;
                match xs.len() {
                    3 | 6 => {}
                    4 if xs[3] != 0.0 => {}
                    4 => return Err(fail("the weight w must not be 0".into())),
                    _ => {
                        return Err(fail(
                            "a vertex takes x y z, optionally w or a colour r g b".into(),
                        ));
                    }
                }
                counts.positions += 1;
            }
            "vt" => {
                let xs = numbers(words).map_err(fail)?;
                match xs.len() {
                    2 | 3 => {}
                    // The format's v defaults to 0; tobj needs it written.
                    1 => rewrites.replace(line, format!("vt {} 0", xs[0])),
                    _ => return Err(fail("a texture coordinate takes u, v and w".into())),
                }
                counts.texcoords += 1;
            }
            "vn" => {
                let xs = numbers(words).map_err(fail)?;
                if xs.len() != 3 {
                    return Err(fail("a normal takes x y z".into()));
                }
                if xs.iter().all(|&x| x == 0.0) {
                    return Err(fail("a normal has a direction: 0 0 0 has none".into()));
                }
                counts.normals += 1;
            }
            "f" | "l" | "p" => {
                let mut corners = 0u64;
                for corner in words {
                    check_corner(corner, &counts).map_err(fail)?;
                    corners += 1;
                }
                if keyword == "f" {
                    if corners < 3 {
                        return Err(fail("a face needs at least three vertices".into()));
                    }
                    counts.faces += 1;
                    counts.corners += corners;
                } else {
                    if corners == 0 {
                        return Err(fail("names no vertex".into()));
                    }
                    counts.points_and_lines += 1;
                    first_point_or_line.get_or_insert((number, line));
                }
            }
            "mtllib" | "usemtl" if words.next().is_none() => {
                return Err(fail(format!("`{keyword}` needs a name")));
            }
            _ => {}
        }
    }
    if let Some((number, line)) = first_point_or_line.filter(|_| counts.faces == 0) {
        return Err(at(
            number,
            line,
            "the file has points and lines but no face (f), and shadelab draws faces",
        ));
    }
    Ok((rewrites.finish(), counts))
}

/// The materials `usemtl` names that `defined` does not know, each once with the
/// number of the first line naming it (from 1).
pub fn undefined_materials(text: &str, defined: impl Fn(&str) -> bool) -> Vec<(usize, &str)> {
    let mut undefined: Vec<(usize, &str)> = Vec::new();
    let mut seen = std::collections::HashSet::new();
    for (number, line) in text.lines().enumerate() {
        let line = line.trim();
        let Some(name) = line
            .strip_prefix("usemtl")
            .filter(|n| n.starts_with(char::is_whitespace))
        else {
            continue;
        };
        let name = name.trim();
        if seen.insert(name) && !defined(name) {
            undefined.push((number + 1, name));
        }
    }
    undefined
}

/// Checks one corner of a face (`v`, `v/vt`, `v//vn` or `v/vt/vn`): indices are
/// whole numbers that name a vertex, texture coordinate and normal given before it
/// (counted from 1, or back from the last with a negative number).
fn check_corner(corner: &str, counts: &ObjCounts) -> Result<(), String> {
    let count = corner.split('/').count();
    // `1/` and `1/2/` leave out what their slash promises (only `v//vn` skips one).
    if corner.ends_with('/') && count > 1 {
        return Err(format!(
            "`{corner}` is not a vertex such as 1, 1/2, 1//3 or 1/2/3"
        ));
    }
    let mut parts = corner.split('/');
    let lists = [
        ("vertex", counts.positions, false),
        ("texture coordinate", counts.texcoords, true),
        ("normal", counts.normals, true),
    ];
    for (what, count, optional) in lists {
        let Some(part) = parts.next() else {
            return Ok(());
        };
        if part.is_empty() && optional {
            continue;
        }
        let index: i64 = part
            .parse()
            .map_err(|_| format!("`{corner}` is not a vertex such as 1, 1/2, 1//3 or 1/2/3"))?;
        if index == 0 || index.unsigned_abs() > count {
            return Err(format!(
                "{what} {index} does not exist (the file has {count} before this line)"
            ));
        }
    }
    if parts.next().is_some() {
        return Err(format!(
            "`{corner}` is not a vertex such as 1, 1/2, 1//3 or 1/2/3"
        ));
    }
    Ok(())
}

/// A texture statement (`map_Kd -s 2 2 my texture.png`): the file named after the
/// options, which may hold spaces, and the options shadelab does not apply.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TextureStatement<'a> {
    /// The file, relative to the MTL file.
    pub file: &'a str,
    /// Options given that shadelab ignores, for a warning.
    pub ignored_options: Vec<&'a str>,
}

/// The options of an MTL texture statement and how many values each takes, from the
/// format's description: -o, -s and -t take one to three numbers.
const TEXTURE_OPTIONS: [(&str, usize, usize); 12] = [
    ("-blendu", 1, 1),
    ("-blendv", 1, 1),
    ("-bm", 1, 1),
    ("-boost", 1, 1),
    ("-cc", 1, 1),
    ("-clamp", 1, 1),
    ("-imfchan", 1, 1),
    ("-mm", 2, 2),
    ("-o", 1, 3),
    ("-s", 1, 3),
    ("-t", 1, 3),
    ("-texres", 1, 1),
];

/// The first word of `text`, or "" when there is none.
fn next_word(text: &str) -> &str {
    text.split_whitespace().next().unwrap_or("")
}

/// Parses what follows a texture statement's keyword.
pub fn texture_statement(arguments: &str) -> Result<TextureStatement<'_>, String> {
    let mut rest = arguments.trim();
    let mut ignored_options = Vec::new();
    while rest.starts_with('-') {
        let option = next_word(rest);
        let Some(&(_, min, max)) = TEXTURE_OPTIONS.iter().find(|(o, ..)| *o == option) else {
            return Err(format!(
                "`{option}` is not a texture option (they are {})",
                TEXTURE_OPTIONS.map(|(o, ..)| o).join(", ")
            ));
        };
        rest = rest[option.len()..].trim_start();
        for taken in 0..max {
            let value = next_word(rest);
            // Past the required values, only numbers belong to the option.
            if value.is_empty() || (taken >= min && value.parse::<f32>().is_err()) {
                break;
            }
            rest = rest[value.len()..].trim_start();
        }
        ignored_options.push(option);
    }
    if rest.is_empty() {
        return Err("names no image file".into());
    }
    Ok(TextureStatement {
        file: rest,
        ignored_options,
    })
}

/// The colour statements of MTL, each `r g b` (or one value for all three).
const MTL_COLOURS: [&str; 5] = ["Ka", "Kd", "Ks", "Ke", "Tf"];
/// The texture statements tobj reads, and the two shadelab reads from what tobj leaves
/// (`norm`, a normal map; `map_Ke`, an emissive map): each must name a file.
const MTL_TEXTURES: [&str; 10] = [
    "map_Ka", "map_Kd", "map_Ks", "map_Ns", "map_ns", "map_NS", "map_d", "bump", "norm", "map_Ke",
];

/// Checks every statement of an MTL file that tobj reads; returns the text tobj can
/// read (a one-value colour written as three).
pub fn check_mtl(text: &str) -> Result<Cow<'_, str>, InvalidValue> {
    let mut rewrites = Rewrites::new(text);
    // Each material's name and line: a second definition would silently replace it.
    let mut materials: std::collections::HashMap<&str, usize> = Default::default();
    for (number, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        let Some(keyword) = words.next() else {
            continue;
        };
        let fail = |what: String| at(number, line, what);
        let arguments = line.trim_start()[keyword.len()..].trim();
        if keyword.starts_with('#') {
            continue;
        }
        if keyword != "newmtl" && materials.is_empty() {
            return Err(fail(
                "comes before any `newmtl`: it belongs to no material".into(),
            ));
        }
        match keyword {
            "newmtl" if arguments.is_empty() => {
                return Err(fail("a material needs a name".into()));
            }
            "newmtl" => {
                if let Some(first) = materials.insert(arguments, number) {
                    return Err(fail(format!(
                        "material `{arguments}` is defined twice (first on line {})",
                        first + 1
                    )));
                }
            }
            k if MTL_COLOURS.contains(&k) => {
                if let Some(form @ ("spectral" | "xyz")) = words.clone().next() {
                    return Err(fail(format!(
                        "`{k} {form}` colours are not supported; give r g b"
                    )));
                }
                let xs = numbers(words).map_err(fail)?;
                if xs.iter().any(|&x| x < 0.0) {
                    return Err(fail(format!("`{k}` must not be negative")));
                }
                match xs.len() {
                    3 => {}
                    1 => rewrites.replace(line, format!("{k} {0} {0} {0}", xs[0])),
                    _ => {
                        return Err(fail(format!(
                            "`{k}` takes r g b, or one value for all three"
                        )));
                    }
                }
            }
            "Ns" | "Ni" | "d" => {
                let xs = numbers(words).map_err(fail)?;
                let [x] = xs[..] else {
                    return Err(fail(format!("`{keyword}` takes one number")));
                };
                let range = match keyword {
                    "Ns" => (0.0..=f32::MAX, "a number ≥ 0"),
                    "Ni" => (0.0..=f32::MAX, "a number ≥ 0"),
                    _ => (0.0..=1.0, "in [0, 1]"),
                };
                if !range.0.contains(&x) {
                    return Err(fail(format!("`{keyword}` must be {}, not {x}", range.1)));
                }
            }
            "illum" => {
                let model = words.next().and_then(|w| w.parse::<u32>().ok());
                if !matches!(model, Some(0..=10)) || words.next().is_some() {
                    return Err(fail("`illum` takes one model number, 0 to 10".into()));
                }
            }
            k if MTL_TEXTURES.contains(&k) || k.eq_ignore_ascii_case("map_bump") => {
                texture_statement(arguments).map_err(fail)?;
            }
            _ => {}
        }
    }
    Ok(rewrites.finish())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn obj_error(text: &str) -> String {
        check_obj(text).unwrap_err().0
    }

    #[test]
    fn obj_statements_are_checked_with_their_line() {
        let triangle = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
        assert!(check_obj(&format!("{triangle}f 1 2 3\n")).is_ok());
        for (extra, expected) in [
            ("v 1 2", "line 4: `v 1 2`: a vertex takes x y z"),
            ("v 1 2 x", "`x` is not a number"),
            ("v 1 2 3 0", "w must not be 0"),
            ("vn 1 0", "a normal takes x y z"),
            ("vn nan 0 1", "`nan` is not a finite number"),
            ("f 1 2", "at least three vertices"),
            ("f 1 2 9", "vertex 9 does not exist (the file has 3"),
            ("f 1 2 -4", "vertex -4 does not exist"),
            ("f 1 2 0", "vertex 0 does not exist"),
            (
                "f 1/1 2 3",
                "texture coordinate 1 does not exist (the file has 0",
            ),
            ("f 1//7 2 3", "normal 7 does not exist"),
            ("f 1/a 2 3", "`1/a` is not a vertex"),
            ("f 1//// 2 3", "`1////` is not a vertex"),
            ("f 1/ 2/ 3/", "`1/` is not a vertex"),
            ("vn 0 0 0", "0 0 0 has none"),
            ("mtllib", "`mtllib` needs a name"),
        ] {
            let err = obj_error(&format!("{triangle}{extra}\n"));
            assert!(err.contains(expected), "{extra}: {err}");
            assert!(err.starts_with("line 4:"), "{extra}: {err}");
        }
        assert!(obj_error(&format!("{triangle}l 1 2\n")).contains("no face"));
    }

    #[test]
    fn materials_no_library_defines_are_found_once_with_their_first_line() {
        let text = "usemtl a\nusemtl b\nusemtl  b\nusemtlx c\nusemtl c\n";
        assert_eq!(
            undefined_materials(text, |n| n == "a"),
            [(2, "b"), (5, "c")]
        );
    }

    #[test]
    fn obj_counts_what_it_will_take() {
        let (text, counts) =
            check_obj("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0.5\nf -4 -3 -2 -1\n").unwrap();
        assert_eq!(counts.positions, 4);
        assert_eq!(
            (counts.faces, counts.corners, counts.triangles()),
            (1, 4, 2)
        );
        assert!(counts.bytes() > 0);
        // `vt u` has the v the format defaults to written out for tobj.
        assert!(text.contains("vt 0.5 0\n") && text.ends_with("f -4 -3 -2 -1\n"));
    }

    #[test]
    fn mtl_statements_are_checked_with_their_line() {
        for (line, expected) in [
            ("Kd 1 0", "`Kd` takes r g b"),
            ("Kd -1 0 0", "`Kd` must not be negative"),
            ("Ka nan 0 0", "not a finite number"),
            ("Ks spectral file.rfl", "not supported"),
            ("Ns 1e39", "not a finite number"),
            ("Ns -1", "`Ns` must be a number ≥ 0, not -1"),
            ("d 2", "`d` must be in [0, 1], not 2"),
            ("d", "`d` takes one number"),
            ("illum 99", "`illum` takes one model number"),
            ("map_Kd", "names no image file"),
            ("map_Kd -s 1 1 1", "names no image file"),
            ("map_Kd -zz 1 a.png", "`-zz` is not a texture option"),
            ("newmtl", "a material needs a name"),
            (
                "newmtl red",
                "material `red` is defined twice (first on line 1)",
            ),
        ] {
            let err = check_mtl(&format!("newmtl red\n{line}\n")).unwrap_err().0;
            assert!(
                err.starts_with(&format!("line 2: `{line}`")),
                "{line}: {err}"
            );
            assert!(err.contains(expected), "{line}: {err}");
        }
        let err = check_mtl("# a library\nKd 1 1 1\n").unwrap_err().0;
        assert!(
            err.starts_with("line 2: `Kd 1 1 1`: comes before any `newmtl`"),
            "{err}"
        );
        let text = check_mtl("newmtl grey\nKd 0.5\nKs 1 1 1\n").unwrap();
        assert_eq!(text, "newmtl grey\nKd 0.5 0.5 0.5\nKs 1 1 1\n");
    }

    #[test]
    fn texture_statements_keep_spaces_and_skip_options() {
        let t = texture_statement("my texture.png").unwrap();
        assert_eq!(t.file, "my texture.png");
        assert!(t.ignored_options.is_empty());
        let t = texture_statement("-s 2 2 -clamp on -bm 0.5 dir/a b.png").unwrap();
        assert_eq!(t.file, "dir/a b.png");
        assert_eq!(t.ignored_options, ["-s", "-clamp", "-bm"]);
        // One to three numbers: -o 0.5 then the file.
        assert_eq!(texture_statement("-o 0.5 a.png").unwrap().file, "a.png");
        assert_eq!(texture_statement("-o 1 2 3 4.png").unwrap().file, "4.png");
    }
}
