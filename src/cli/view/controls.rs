//! What the viewer's keys and mouse change: the reflection model, the shading mode,
//! the component view, the wireframe, MSAA, the model's main parameter, and the orbit
//! camera. Kept apart from the window so that each key's effect is a plain function of
//! the state, tested without a display; the window only turns events into [`Action`]s.

use std::f32::consts::PI;

use anyhow::Result;
use shadelab::Scene;
use shadelab::scene::{Brdf, Camera, Component, Overrides, Param, ParamRange, ParamValue, Shading};

/// What a key asks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Action {
    /// The next reflection model (in `--brdf list`'s order).
    NextModel,
    /// The one before.
    PreviousModel,
    /// The next shading mode: flat, Gouraud, Phong.
    NextShading,
    /// This shading mode.
    Shade(Shading),
    /// The next component view: all, ambient, diffuse, specular, normal, depth, uv.
    NextComponent,
    /// The one before.
    PreviousComponent,
    /// Triangle edges on or off.
    ToggleWireframe,
    /// The next sample count the device supports.
    NextMsaa,
    /// The model's main parameter one step up.
    Raise,
    /// One step down.
    Lower,
    /// Back to the scene's camera.
    ResetCamera,
    /// Print the keys.
    Help,
    /// Close the window.
    Quit,
}

/// Every key, what it does, and what `h` says of it: the one table the keyboard,
/// `--keys` and the help read.
pub const KEYS: &[(&str, Action, &str)] = &[
    ("b", Action::NextModel, "next reflection model"),
    ("B", Action::PreviousModel, "previous reflection model"),
    (
        "s",
        Action::NextShading,
        "next shading mode: flat, gouraud, phong",
    ),
    ("f", Action::Shade(Shading::Flat), "flat shading (per face)"),
    (
        "g",
        Action::Shade(Shading::Gouraud),
        "Gouraud shading (per vertex)",
    ),
    (
        "p",
        Action::Shade(Shading::Phong),
        "Phong shading (per fragment)",
    ),
    (
        "c",
        Action::NextComponent,
        "next view: all, ambient, diffuse, specular, normal, depth, uv",
    ),
    ("C", Action::PreviousComponent, "previous view"),
    ("w", Action::ToggleWireframe, "wireframe on/off"),
    ("m", Action::NextMsaa, "next MSAA sample count"),
    (
        "+",
        Action::Raise,
        "raise the model's main parameter (shininess, roughness, σ, α, η)",
    ),
    ("=", Action::Raise, "the same as +"),
    ("-", Action::Lower, "lower it"),
    ("r", Action::ResetCamera, "back to the scene's camera"),
    ("h", Action::Help, "print these keys"),
    ("q", Action::Quit, "quit"),
    ("escape", Action::Quit, "quit"),
];

/// The action of the key named `name` (a character, or `escape`).
pub fn action(name: &str) -> Option<Action> {
    KEYS.iter().find(|(key, ..)| *key == name).map(|k| k.1)
}

/// Keys to press in turn (`--keys`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct KeyPresses(pub Vec<Action>);

/// `--keys`: key names separated by spaces, each one of [`KEYS`].
pub fn parse_keys(text: &str) -> Result<KeyPresses, String> {
    text.split_whitespace()
        .map(|name| {
            action(name).ok_or_else(|| {
                let names: Vec<&str> = KEYS.iter().map(|k| k.0).collect();
                format!("unknown key `{name}`; the keys are {}", names.join(" "))
            })
        })
        .collect::<Result<_, _>>()
        .map(KeyPresses)
}

/// The help `h` prints, and the mouse.
pub fn help() -> String {
    let mut text = String::from(
        "shadelab view: drag with the left button to turn the camera round its target, \
         scroll to move closer or farther\n",
    );
    for (key, _, meaning) in KEYS {
        text.push_str(&format!("  {key:<7} {meaning}\n"));
    }
    text
}

/// What an action changed.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Change {
    /// Nothing (a parameter at its limit, a model without one).
    Nothing,
    /// The camera only: the next frame is drawn from it.
    Camera,
    /// The scene: it is prepared again. The line says what is shown now.
    Scene(String),
    /// Print the keys.
    Help,
    /// Close the window.
    Quit,
}

/// The viewer's state: the scene as the flags gave it, what the keys changed in it,
/// and the camera's turn round the scene's own.
#[derive(Debug)]
pub struct Controls {
    base: Scene,
    brdf: Brdf,
    shading: Shading,
    component: Component,
    wireframe: bool,
    msaa: u32,
    /// The sample counts the device supports, in order.
    msaa_choices: Vec<u32>,
    /// The main parameter's value as the keys set it (the scene's own until then).
    param: Option<(Param, f32)>,
    yaw: f32,
    pitch: f32,
    zoom: f32,
}

impl Controls {
    /// Controls over `base`, whose first material says the model and the shading
    /// shown first; `msaa_choices` are the sample counts `m` cycles through.
    pub fn new(base: Scene, msaa_choices: Vec<u32>) -> Controls {
        let first = base.materials.first();
        Controls {
            brdf: first.map_or(Brdf::BlinnPhong, |m| m.brdf),
            shading: first.map_or(Shading::Phong, |m| m.shading),
            component: base.image.component,
            wireframe: base.image.wireframe,
            msaa: base.image.msaa,
            msaa_choices,
            param: None,
            yaw: 0.0,
            pitch: 0.0,
            zoom: 1.0,
            base,
        }
    }

    /// Does what `action` asks.
    pub fn apply(&mut self, action: Action) -> Change {
        match action {
            Action::NextModel => self.brdf = step(&Brdf::ALL, self.brdf, 1),
            Action::PreviousModel => self.brdf = step(&Brdf::ALL, self.brdf, -1),
            Action::NextShading => self.shading = step(&Shading::ALL, self.shading, 1),
            Action::Shade(shading) => self.shading = shading,
            Action::NextComponent => self.component = step(&Component::ALL, self.component, 1),
            Action::PreviousComponent => self.component = step(&Component::ALL, self.component, -1),
            Action::ToggleWireframe => self.wireframe = !self.wireframe,
            Action::NextMsaa => {
                let choices = &self.msaa_choices;
                self.msaa = match choices.iter().position(|&n| n == self.msaa) {
                    Some(i) => choices[(i + 1) % choices.len()],
                    None => choices.first().copied().unwrap_or(1),
                };
            }
            Action::Raise | Action::Lower => {
                let Some((param, value)) = self.main_param() else {
                    return Change::Nothing;
                };
                let stepped = step_param(param, value, action == Action::Raise);
                if stepped == value {
                    return Change::Nothing;
                }
                self.param = Some((param, stepped));
            }
            Action::ResetCamera => {
                (self.yaw, self.pitch, self.zoom) = (0.0, 0.0, 1.0);
                return Change::Camera;
            }
            Action::Help => return Change::Help,
            Action::Quit => return Change::Quit,
        }
        // A parameter set for one model is not another's.
        if let Some((param, _)) = self.param
            && self.brdf.main_param() != Some(param)
        {
            self.param = None;
        }
        Change::Scene(self.describe())
    }

    /// The model's main parameter and its value now (the first material's until a key
    /// set it).
    fn main_param(&self) -> Option<(Param, f32)> {
        let param = self.brdf.main_param()?;
        if let Some((set, value)) = self.param
            && set == param
        {
            return Some((param, value));
        }
        match self.base.materials.first()?.get(param) {
            ParamValue::Scalar(value) => Some((param, value)),
            ParamValue::Color(_) => None,
        }
    }

    /// Turns the camera by a drag of `dx`, `dy` window widths and heights: a drag
    /// across the whole window is half a turn round, a full height a quarter turn up.
    pub fn drag(&mut self, dx: f32, dy: f32) -> Change {
        self.yaw -= dx * PI;
        // Dragging down lifts the eye over the target, as a trackball does.
        self.pitch = (self.pitch + dy * PI / 2.0).clamp(-PI, PI);
        Change::Camera
    }

    /// Moves the camera closer (positive `lines`) or farther, 10% a wheel line.
    pub fn scroll(&mut self, lines: f32) -> Change {
        self.zoom = (self.zoom * 0.9f32.powf(lines)).clamp(0.05, 20.0);
        Change::Camera
    }

    /// The scene to prepare for a window of `size`: the flags' scene with what the keys
    /// changed.
    pub fn scene(&self, size: (u32, u32)) -> Result<Scene> {
        let mut scene = self.base.clone();
        Overrides {
            size: Some(size),
            msaa: Some(self.msaa),
            component: Some(self.component),
            brdf: Some(self.brdf),
            shading: Some(self.shading),
            params: self
                .param
                .map(|(param, value)| (param.key().to_owned(), ParamValue::Scalar(value)))
                .into_iter()
                .collect(),
            ..Overrides::default()
        }
        .apply(&mut scene)?;
        scene.image.wireframe = self.wireframe;
        Ok(scene)
    }

    /// The camera to draw `scene` (as [`Controls::scene`] made it) from now.
    pub fn camera(&self, scene: &Scene) -> Camera {
        scene
            .resolved_camera()
            .orbited(self.yaw, self.pitch, self.zoom)
    }

    /// What is shown, for the window's title and the line each change prints.
    pub fn describe(&self) -> String {
        let mut parts = vec![
            self.brdf.name().to_owned(),
            format!("{} shading", self.shading.name()),
            self.component.name().to_owned(),
        ];
        if let Some((param, value)) = self.main_param() {
            parts.push(format!("{} {}", param.key(), trimmed(value)));
        }
        parts.push(format!("{}x MSAA", self.msaa));
        if self.wireframe {
            parts.push("wireframe".to_owned());
        }
        parts.join(" · ")
    }
}

/// The item `by` places after `current` in `all`, round the end.
fn step<T: Copy + PartialEq>(all: &[T], current: T, by: isize) -> T {
    let i = all.iter().position(|&x| x == current).unwrap_or(0) as isize;
    all[(i + by).rem_euclid(all.len() as isize) as usize]
}

/// One key's step of a parameter, kept within its range: a factor of √2 for an
/// exponent (it spans orders of magnitude), a twentieth of the range otherwise.
fn step_param(param: Param, value: f32, up: bool) -> f32 {
    match param.range() {
        ParamRange::NotNegative => {
            if up {
                (value * std::f32::consts::SQRT_2).max(1.0)
            } else if value > 1.0 {
                (value / std::f32::consts::SQRT_2).max(1.0)
            } else {
                0.0
            }
        }
        ParamRange::Closed(min, max) => {
            let step = (max - min) / 20.0;
            (value + if up { step } else { -step }).clamp(min, max)
        }
        ParamRange::AboveZeroTo(max) => {
            let step = max / 20.0;
            (value + if up { step } else { -step }).clamp(step, max)
        }
    }
}

/// A value with at most three decimals and no trailing zeros.
fn trimmed(value: f32) -> String {
    let text = format!("{value:.3}");
    text.trim_end_matches('0').trim_end_matches('.').to_owned()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn controls() -> Controls {
        Controls::new(Scene::default_scene().unwrap(), vec![1, 2, 4, 8])
    }

    #[test]
    fn every_key_of_the_table_parses_and_an_unknown_one_is_named() {
        for (key, action, _) in KEYS {
            assert_eq!(parse_keys(key), Ok(KeyPresses(vec![*action])));
        }
        assert_eq!(
            parse_keys("g  w +"),
            Ok(KeyPresses(vec![
                Action::Shade(Shading::Gouraud),
                Action::ToggleWireframe,
                Action::Raise
            ]))
        );
        let error = parse_keys("g x").unwrap_err();
        assert!(
            error.starts_with("unknown key `x`; the keys are b B s"),
            "{error}"
        );
    }

    #[test]
    fn the_readme_lists_every_key() {
        let readme =
            std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).unwrap();
        let table = &readme[readme.find("| key | does |").expect("the keys' table")..];
        let table = &table[..table.find("\n\n").unwrap_or(table.len())];
        for (key, ..) in KEYS {
            let shown = match *key {
                "escape" => "`Esc`".to_owned(),
                key => format!("`{key}`"),
            };
            assert!(table.contains(&shown), "README's keys lack {shown}");
        }
    }

    #[test]
    fn shading_and_views_cycle_round_and_reach_the_scene() {
        let mut c = controls();
        assert_eq!(c.shading, Shading::Phong);
        c.apply(Action::NextShading);
        assert_eq!(c.shading, Shading::Flat);
        c.apply(Action::Shade(Shading::Gouraud));
        for _ in 0..Component::ALL.len() - 1 {
            c.apply(Action::NextComponent);
        }
        assert_eq!(c.component, Component::Uv);
        assert_eq!(
            c.apply(Action::NextComponent),
            Change::Scene(c.describe()),
            "a change says what is shown"
        );
        assert_eq!(c.component, Component::All);
        c.apply(Action::ToggleWireframe);
        c.apply(Action::NextMsaa);
        let scene = c.scene((64, 48)).unwrap();
        assert!(
            scene
                .materials
                .iter()
                .all(|m| m.shading == Shading::Gouraud)
        );
        assert_eq!(
            (scene.image.width, scene.image.height, scene.image.msaa),
            (64, 48, 8)
        );
        assert!(scene.image.wireframe);
        c.apply(Action::ToggleWireframe);
        assert!(!c.scene((64, 48)).unwrap().image.wireframe);
    }

    #[test]
    fn the_main_parameter_steps_within_its_range_and_belongs_to_its_model() {
        let mut c = controls();
        // The default scene's gold: Cook-Torrance, roughness in steps of 0.05, ≤ 1.
        assert_eq!(c.brdf, Brdf::CookTorrance);
        assert_eq!(c.main_param(), Some((Param::Roughness, 0.32)));
        c.apply(Action::Raise);
        assert_eq!(c.main_param(), Some((Param::Roughness, 0.37)));
        assert_eq!(c.scene((32, 32)).unwrap().materials[0].roughness, 0.37);
        for _ in 0..40 {
            c.apply(Action::Raise);
        }
        assert_eq!(c.main_param(), Some((Param::Roughness, 1.0)));
        assert_eq!(c.apply(Action::Raise), Change::Nothing);
        // Blinn-Phong's exponent by factors of √2; the roughness set is not its.
        while c.brdf != Brdf::BlinnPhong {
            c.apply(Action::PreviousModel);
        }
        assert_eq!(c.param, None, "roughness is not Blinn-Phong's");
        let (param, before) = c.main_param().unwrap();
        assert_eq!(param, Param::Shininess);
        c.apply(Action::Raise);
        let after = c.main_param().unwrap().1;
        assert!((after - (before * std::f32::consts::SQRT_2).max(1.0)).abs() < 1e-3);
        let scene = c.scene((32, 32)).unwrap();
        assert!(scene.materials.iter().all(|m| m.shininess == after));
        // α stays above zero however far it is lowered.
        while c.brdf != Brdf::AnisoGgx {
            c.apply(Action::NextModel);
        }
        for _ in 0..40 {
            c.apply(Action::Lower);
        }
        assert_eq!(c.main_param(), Some((Param::AlphaX, 0.05)));
        c.scene((32, 32)).unwrap();
        // Lambert has none.
        while c.brdf != Brdf::Lambert {
            c.apply(Action::PreviousModel);
        }
        assert_eq!(c.apply(Action::Raise), Change::Nothing);
    }

    #[test]
    fn the_camera_turns_zooms_and_resets() {
        let mut c = controls();
        let scene = c.scene((64, 48)).unwrap();
        let home = c.camera(&scene);
        c.drag(0.5, 0.0);
        c.scroll(3.0);
        let moved = c.camera(&scene);
        assert!((moved.position - home.position).length() > 0.1);
        let distance = |cam: &Camera| (cam.position - cam.target).length();
        assert!((distance(&moved) - distance(&home) * 0.729).abs() < 1e-3);
        assert_eq!(c.apply(Action::ResetCamera), Change::Camera);
        assert!((c.camera(&scene).position - home.position).length() < 1e-5);
    }
}
