//! `shadelab view`: the scene in a window, drawn by the same renderer as `render` (each
//! frame offscreen, then copied into the window's swapchain: `render::window`), with
//! an orbit camera and keys that switch the model, the shading, the view, the
//! wireframe and MSAA and step the model's main parameter ([`controls::KEYS`]).
//!
//! For tests and scripts: `--frames N` quits after N frames, `--keys` presses keys one
//! frame apart, `--screenshot FILE` writes the last image presented.

pub mod controls;

use std::collections::VecDeque;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::{Duration, Instant};

use anyhow::{Context as _, Result, bail};
use shadelab::render::window::{
    PresentMode, PresentOptions, Presenter, Shown, renderer_for_window,
};
use shadelab::{FrameOptions, Frames, PixelFormat, Renderer, RendererOptions, Scene};
use winit::application::ApplicationHandler;
use winit::dpi::PhysicalSize;
use winit::event::{ElementState, KeyEvent, MouseButton, MouseScrollDelta, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::keyboard::{Key, NamedKey};
use winit::window::{Window, WindowId};

use self::controls::{Action, Change, Controls};
use super::common::{self, GlobalArgs, say, validation_verdict, warn_if_software};
use super::scene_args::{BrdfChoice, SceneArgs};

/// Open the scene in a window: drag to turn the camera, scroll to zoom, keys to switch
/// the model, shading, view, wireframe and MSAA (h lists them). Example:
///   shadelab view --mesh assets/bunny.obj --brdf blinn-phong
#[derive(Debug, clap::Args)]
#[command(verbatim_doc_comment)]
pub struct ViewArgs {
    #[command(flatten)]
    scene: SceneArgs,

    /// How frames reach the screen: fifo (in step with the display, no tearing; every
    /// device has it), mailbox (the newest frame at each refresh) or immediate (at
    /// once, may tear), where the window system offers them. Example: --present-mode mailbox
    #[arg(long, value_name = "MODE", default_value = "fifo", value_parser = present_mode)]
    present_mode: PresentMode,

    /// Close the window after N frames have been presented (scripted runs, tests).
    /// Example: --frames 3
    #[arg(long, value_name = "N", value_parser = common::whole_number(1, u64::MAX), allow_hyphen_values = true)]
    frames: Option<u64>,

    /// Keys pressed one frame apart, from after the first frame, as if typed (names as
    /// h lists them, separated by spaces). Example: --keys "g w +"
    #[arg(long, value_name = "KEYS", value_parser = controls::parse_keys)]
    keys: Option<controls::KeyPresses>,

    /// When the window closes, write the last image it presented, read back from the
    /// swapchain, to this PNG. Example: --screenshot shot.png
    #[arg(long, value_name = "FILE.png")]
    screenshot: Option<PathBuf>,

    #[command(flatten)]
    renderer: common::RendererArgs,
}

/// The longest side of an X11 window: the protocol's coordinates are 16-bit signed.
const MAX_WINDOW_SIDE: u32 = i16::MAX as u32;

fn present_mode(text: &str) -> Result<PresentMode, String> {
    text.parse()
}

/// Opens the window and runs until it is closed (or `--frames` are presented).
pub fn view(global: &GlobalArgs, args: &ViewArgs) -> Result<()> {
    if args.scene.brdf == Some(BrdfChoice::List) {
        super::render::list_brdfs();
        return Ok(());
    }
    common::check_outputs(&[("--screenshot", args.screenshot.as_deref())])?;
    if let Some(path) = &args.screenshot {
        if PixelFormat::for_path(path)? != PixelFormat::Srgb8 {
            bail!("--screenshot writes the window's 8-bit picture: name it FILE.png");
        }
    }
    let keys = args.keys.clone().map(|k| k.0).unwrap_or_default();
    if let Some(frames) = args.frames
        && frames <= keys.len() as u64
    {
        bail!(
            "--keys presses {} keys a frame apart after the first: give --frames more than {}",
            keys.len(),
            keys.len()
        );
    }
    let scene = args.scene.load_scene()?;
    let (width, height) = (scene.image.width, scene.image.height);
    if width > MAX_WINDOW_SIDE || height > MAX_WINDOW_SIDE {
        bail!(
            "a {width}x{height} window is larger than X11 windows can be (at most \
             {MAX_WINDOW_SIDE} pixels a side); give a smaller --size"
        );
    }
    let options = args.renderer.options(global)?;
    let event_loop = open_display()?;
    let mut app = App {
        args,
        options,
        base: Some(scene),
        keys: keys.into(),
        view: None,
        error: None,
        presented: 0,
        frame_time: FrameClock::default(),
    };
    event_loop
        .run_app(&mut app)
        .context("the window's event loop failed")?;
    if let Some(error) = app.error {
        return Err(error);
    }
    let Some(mut view) = app.view else {
        bail!("the window closed before it was shown");
    };
    if let Some(path) = &args.screenshot {
        let image = view
            .presenter
            .screenshot()?
            .context("no frame was presented, so there is no screenshot")?;
        image.save(path)?;
        say!(
            "wrote {} ({}x{}, the last of {} frames presented)",
            path.display(),
            image.width(),
            image.height(),
            app.presented
        );
    }
    let log = view.renderer.validation_log();
    drop(view);
    validation_verdict(&log)
}

/// The event loop of the display `DISPLAY` names, or a clear word on what is missing.
fn open_display() -> Result<EventLoop<()>> {
    let set = |name: &str| std::env::var_os(name).is_some_and(|v| !v.is_empty());
    if !set("DISPLAY") {
        if set("WAYLAND_DISPLAY") {
            bail!(
                "shadelab view opens X11 windows and DISPLAY is not set: run it under XWayland \
                 (most Wayland desktops set DISPLAY for it)"
            );
        }
        bail!(
            "no display to open a window on: DISPLAY is not set (run it on a desktop, or \
             under a virtual X server: `xvfb-run -a shadelab view`, Debian's package xvfb)"
        );
    }
    // winit panics, rather than failing, without libxkbcommon-x11: say so first.
    if xkbcommon_dl::xkbcommon_option().is_none()
        || xkbcommon_dl::x11::xkbcommon_x11_option().is_none()
    {
        bail!(
            "shadelab view needs libxkbcommon and libxkbcommon-x11 to read the keyboard: \
             `sudo apt-get install libxkbcommon-x11-0` on Debian or Ubuntu"
        );
    }
    // What else winit cannot set up (an X server without XInput or XKB) it panics on:
    // turned into an error here, with its message.
    let hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    let created = std::panic::catch_unwind(EventLoop::new);
    std::panic::set_hook(hook);
    match created {
        Ok(Ok(event_loop)) => Ok(event_loop),
        Ok(Err(e)) => Err(anyhow::anyhow!(
            "cannot open the display {}: {e}",
            std::env::var("DISPLAY").unwrap_or_default()
        )),
        Err(panic) => {
            let reason = panic
                .downcast_ref::<String>()
                .map(String::as_str)
                .or_else(|| panic.downcast_ref::<&str>().copied())
                .unwrap_or("the window library gave up");
            bail!("cannot set up windows on this display: {reason}")
        }
    }
}

/// The window and what draws into it, made once the event loop runs.
struct View {
    // Dropped in this order: the frames and the presenter (both wait for their work),
    // the renderer, then the window (the presenter's surface holds it too).
    frames: Option<Frames>,
    presenter: Presenter,
    renderer: Renderer,
    controls: Controls,
    /// The scene the frames were prepared from, and the window size it was for.
    prepared: Option<(Scene, (u32, u32))>,
    /// The left button is down at this cursor position (a drag turns the camera).
    drag: Option<(f64, f64)>,
    cursor: (f64, f64),
    window: Arc<Window>,
}

struct App<'a> {
    args: &'a ViewArgs,
    options: RendererOptions,
    /// The scene the flags describe, until the window is made.
    base: Option<Scene>,
    /// `--keys` still to press.
    keys: VecDeque<Action>,
    view: Option<View>,
    error: Option<anyhow::Error>,
    presented: u64,
    frame_time: FrameClock,
}

impl App<'_> {
    /// Stops the event loop with `error`, reported when `view` returns.
    fn fail(&mut self, event_loop: &ActiveEventLoop, error: anyhow::Error) {
        self.error.get_or_insert(error);
        event_loop.exit();
    }

    fn open(&mut self, event_loop: &ActiveEventLoop) -> Result<View> {
        let Some(base) = self.base.take() else {
            bail!("the window was opened twice");
        };
        let (width, height) = (base.image.width, base.image.height);
        let attributes = Window::default_attributes()
            .with_title("shadelab")
            .with_inner_size(PhysicalSize::new(width, height));
        let window = Arc::new(
            event_loop
                .create_window(attributes)
                .context("cannot open a window")?,
        );
        let renderer = renderer_for_window(&*window, &self.options)?;
        warn_if_software(renderer.adapter());
        let presenter = Presenter::new(
            &renderer,
            Arc::clone(&window),
            PresentOptions {
                mode: self.args.present_mode,
                frames_in_flight: 2,
                screenshots: self.args.screenshot.is_some(),
                timeout: self.options.timeout,
            },
        )?;
        let msaa_choices = [1, 2, 4, 8]
            .into_iter()
            .filter(|&n| renderer.effective_msaa(n, PixelFormat::Srgb8) == n)
            .collect();
        let controls = Controls::new(base, msaa_choices);
        say!("{}", controls.describe());
        Ok(View {
            frames: None,
            presenter,
            renderer,
            controls,
            prepared: None,
            drag: None,
            cursor: (0.0, 0.0),
            window,
        })
    }

    /// Draws and presents one frame, preparing the scene again first where a key or
    /// the window's size changed it.
    fn draw(&mut self, event_loop: &ActiveEventLoop) -> Result<()> {
        let Some(view) = self.view.as_mut() else {
            return Ok(());
        };
        let size = view.window.inner_size();
        let size = (size.width, size.height);
        if size.0 == 0 || size.1 == 0 {
            return Ok(()); // minimised: nothing to draw until it has an area again
        }
        if view.prepared.as_ref().is_none_or(|(_, s)| *s != size) {
            view.prepare(size)?;
        }
        let (Some(frames), Some((scene, _))) = (view.frames.as_mut(), view.prepared.as_ref())
        else {
            return Ok(());
        };
        frames.submit(&view.controls.camera(scene))?;
        if view.presenter.present(frames, size)? == Shown::Skipped {
            return Ok(());
        }
        self.presented += 1;
        if let Some(ms) = self.frame_time.tick() {
            view.window.set_title(&format!(
                "shadelab — {} — {ms:.1} ms a frame",
                view.controls.describe()
            ));
        }
        if self.args.frames.is_some_and(|n| self.presented >= n) {
            event_loop.exit();
            return Ok(());
        }
        if let Some(action) = self.keys.pop_front() {
            self.act(event_loop, action)?;
        }
        Ok(())
    }

    /// Does what a key asks.
    fn act(&mut self, event_loop: &ActiveEventLoop, action: Action) -> Result<()> {
        let Some(view) = self.view.as_mut() else {
            return Ok(());
        };
        match view.controls.apply(action) {
            Change::Scene(line) => {
                say!("{line}");
                view.prepared = None;
            }
            Change::Help => say!("{}", controls::help().trim_end()),
            Change::Quit => event_loop.exit(),
            Change::Camera | Change::Nothing => {}
        }
        Ok(())
    }
}

impl View {
    /// Prepares the scene the controls describe for a window of `size`.
    fn prepare(&mut self, size: (u32, u32)) -> Result<()> {
        // The old frames go first: their attachments are not needed twice over.
        self.frames = None;
        let scene = self.controls.scene(size)?;
        let frames = self.renderer.prepare(
            &scene,
            PixelFormat::Srgb8,
            FrameOptions {
                frames_in_flight: 2,
                readback: false,
                ..FrameOptions::default()
            },
        )?;
        self.frames = Some(frames);
        self.prepared = Some((scene, size));
        Ok(())
    }
}

impl ApplicationHandler for App<'_> {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.view.is_some() {
            return;
        }
        match self.open(event_loop) {
            Ok(view) => self.view = Some(view),
            Err(e) => self.fail(event_loop, e),
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _: WindowId, event: WindowEvent) {
        let outcome = match event {
            WindowEvent::CloseRequested => {
                event_loop.exit();
                Ok(())
            }
            WindowEvent::RedrawRequested => self.draw(event_loop),
            WindowEvent::KeyboardInput {
                event:
                    KeyEvent {
                        logical_key,
                        state: ElementState::Pressed,
                        ..
                    },
                ..
            } => match key_action(&logical_key) {
                Some(action) => self.act(event_loop, action),
                None => Ok(()),
            },
            WindowEvent::MouseInput {
                state,
                button: MouseButton::Left,
                ..
            } => {
                if let Some(view) = self.view.as_mut() {
                    view.drag = (state == ElementState::Pressed).then_some(view.cursor);
                }
                Ok(())
            }
            WindowEvent::CursorMoved { position, .. } => {
                if let Some(view) = self.view.as_mut() {
                    view.cursor = (position.x, position.y);
                    if let Some((x, y)) = view.drag {
                        let size = view.window.inner_size();
                        let (w, h) = (f64::from(size.width.max(1)), f64::from(size.height.max(1)));
                        view.controls
                            .drag(((position.x - x) / w) as f32, ((position.y - y) / h) as f32);
                        view.drag = Some(view.cursor);
                    }
                }
                Ok(())
            }
            WindowEvent::MouseWheel { delta, .. } => {
                if let Some(view) = self.view.as_mut() {
                    let lines = match delta {
                        MouseScrollDelta::LineDelta(_, y) => y,
                        MouseScrollDelta::PixelDelta(p) => (p.y / 40.0) as f32,
                    };
                    view.controls.scroll(lines);
                }
                Ok(())
            }
            _ => Ok(()),
        };
        if let Err(e) = outcome {
            self.fail(event_loop, e);
        }
    }

    fn about_to_wait(&mut self, event_loop: &ActiveEventLoop) {
        // Draw continuously while the window has an area; a minimised one waits for
        // its next event (a resize) instead of spinning.
        match &self.view {
            Some(view)
                if view.window.inner_size().width > 0 && view.window.inner_size().height > 0 =>
            {
                event_loop.set_control_flow(ControlFlow::Poll);
                view.window.request_redraw();
            }
            _ => event_loop.set_control_flow(ControlFlow::Wait),
        }
    }
}

/// The action of a key pressed in the window.
fn key_action(key: &Key) -> Option<Action> {
    match key {
        Key::Named(NamedKey::Escape) => controls::action("escape"),
        Key::Character(text) => controls::action(text.as_str()),
        _ => None,
    }
}

/// The time between presented frames, averaged over about half a second.
#[derive(Default)]
struct FrameClock {
    since: Option<Instant>,
    frames: u32,
}

impl FrameClock {
    /// Counts a frame; every half second, the mean milliseconds a frame since the last.
    fn tick(&mut self) -> Option<f64> {
        let now = Instant::now();
        let Some(since) = self.since else {
            self.since = Some(now);
            return None;
        };
        self.frames += 1;
        let elapsed = now - since;
        if elapsed < Duration::from_millis(500) {
            return None;
        }
        let ms = elapsed.as_secs_f64() * 1e3 / f64::from(self.frames);
        self.since = Some(now);
        self.frames = 0;
        Some(ms)
    }
}
