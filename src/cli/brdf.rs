//! `shadelab brdf`: the lecture's BRDF properties checked numerically for each model
//! (energy conservation and reciprocity), the Blinn-Phong exponent that matches a
//! Phong exponent, and polar plots of lobes. The models are evaluated by the
//! renderer's own GLSL in a compute shader and every value is checked against the CPU
//! reference (`--backend cpu`: the reference alone, without Vulkan). The library side
//! is `shadelab::brdf_analysis`.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context as _, Result, bail};
use shadelab::RendererOptions;
use shadelab::brdf_analysis::{
    self, Agreement, BlinnFit, Claim, CpuEvaluator, CrossChecked, Evaluator, GpuEvaluator, Report,
    Settings, Subject, plot,
};

use super::common::{Backend, say};

/// Check energy conservation and reciprocity of every reflection model numerically.
/// Examples:
///   shadelab brdf                                  the default table of every model
///   shadelab brdf --material cook-torrance:roughness=0.5:metallic=1:base_color=1
///   shadelab brdf --fit-blinn 8                    Blinn-Phong's exponent for Phong's 8
///   shadelab brdf --plot lobes.svg --material phong:shininess=8 --material blinn-phong:shininess=32
#[derive(Debug, clap::Args)]
#[command(verbatim_doc_comment)]
pub struct BrdfArgs {
    /// A material to measure (repeatable): a model and its parameters as
    /// MODEL[:KEY=VALUE]..., the keys of `shadelab render --brdf list`; without one,
    /// the table measures every model at the parameter sets `--list` shows.
    /// Example: --material blinn-phong-normalized:shininess=64:diffuse=0:specular=1
    #[arg(long = "material", value_name = "SPEC", value_parser = parse_subject)]
    materials: Vec<Subject>,

    /// Print the default parameter sets and exit. Example: --list
    #[arg(long)]
    list: bool,

    /// Incidence angles θi, degrees from the normal, of the albedo and of the fit
    /// (repeatable); by default 0, 15, 30, 45, 60, 75, 85, 89 (the fit stops at 75).
    /// Example: --incidence 0 --incidence 60
    #[arg(long = "incidence", value_name = "DEGREES")]
    incidences: Vec<f64>,

    /// Rings of the hemisphere quadrature (2·N² directions about the mirror direction).
    /// Example: --rings 192
    /// 32 to 1024.
    #[arg(long, value_name = "N", default_value_t = Settings::default().rings as u64, value_parser = super::common::whole_number(32, 1024), allow_hyphen_values = true)]
    rings: u64,

    /// Random pairs of directions for reciprocity (at least one; as many as memory
    /// allows). Example: --pairs 100000
    #[arg(long, value_name = "N", default_value_t = Settings::default().pairs as u64, value_parser = super::common::whole_number(1, u64::MAX), allow_hyphen_values = true)]
    pairs: u64,

    /// Find the Blinn-Phong exponent whose highlight best matches Phong's at exponent P
    /// (least squares over the lobe, at each incidence). Example: --fit-blinn 8
    #[arg(long, value_name = "P")]
    fit_blinn: Option<f64>,

    /// Draw the lobes of the --material list (or of Phong p = 8, Blinn-Phong p = 32,
    /// Cook-Torrance and Lambert) in polar form as SVG. Example: --plot lobes.svg
    #[arg(long, value_name = "FILE.svg", value_parser = super::common::svg_path)]
    plot: Option<PathBuf>,

    /// The light's incidence in the plot, degrees. Example: --plot-incidence 60
    #[arg(long, value_name = "DEGREES", default_value_t = 45.0)]
    plot_incidence: f64,

    /// Also write everything measured as JSON. Example: --json brdf.json
    #[arg(long, value_name = "FILE")]
    json: Option<PathBuf>,

    /// Evaluate with the renderer's GLSL on the Vulkan device (checked against the CPU
    /// reference), or with the CPU reference alone. Example: --backend cpu
    #[arg(long, value_name = "BACKEND", value_enum, default_value_t = Backend::Vulkan)]
    backend: Backend,
}

fn parse_subject(text: &str) -> std::result::Result<Subject, String> {
    text.parse().map_err(|e: shadelab::Error| e.to_string())
}

/// The lobes `--plot` draws without `--material`: the lecture's Phong p = 8 beside
/// Blinn-Phong p = 32, a microfacet lobe and the diffuse one.
const PLOT_SUBJECTS: &[&str] = &[
    "phong:diffuse=0:specular=1:shininess=8",
    "blinn-phong:diffuse=0:specular=1:shininess=32",
    "cook-torrance:base_color=1:metallic=1:roughness=0.4",
    "lambert:diffuse=1",
];

/// The incidences of the fit: at 85° and beyond Phong's lobe is mostly below the
/// horizon, and the fit says more about the horizon than about the lobes.
const FIT_INCIDENCES: &[f64] = &[0.0, 15.0, 30.0, 45.0, 60.0, 75.0];

/// The largest difference of a GPU value from the CPU reference's, relative to the
/// material's peak value, that still counts as agreement: 32-bit floats, and two
/// independently written forms of each formula.
const AGREEMENT_TOLERANCE: f64 = 1e-3;

/// Everything one run measured, for `--json`.
#[derive(Debug, serde::Serialize)]
struct Output<'a> {
    table: Option<&'a Report>,
    fit_blinn: Option<&'a BlinnFit>,
    lobes: Vec<PlottedLobe>,
    /// Present when the GPU's values were checked against the CPU reference.
    agreement: Option<Agreement>,
}

#[derive(Debug, serde::Serialize)]
struct PlottedLobe {
    label: String,
    incidence: f64,
    peak: f64,
    peak_angle: f64,
}

/// The evaluator `--backend` names.
enum Evaluating {
    Gpu(CrossChecked<GpuEvaluator>),
    Cpu(CpuEvaluator),
}

impl BrdfArgs {
    /// The sampling the flags ask for, checked.
    fn settings(&self) -> Result<Settings> {
        let settings = Settings {
            incidences: if self.incidences.is_empty() {
                Settings::default().incidences
            } else {
                self.incidences.clone()
            },
            // In range (the flags' parsers), and counts of what memory will hold.
            rings: self.rings as usize,
            pairs: usize::try_from(self.pairs).unwrap_or(usize::MAX),
            ..Settings::default()
        };
        settings.check()?;
        Ok(settings)
    }
}

impl Evaluating {
    /// The CPU reference, or the renderer's GLSL on the device `options` pick,
    /// cross-checked against it.
    fn new(backend: Backend, options: &RendererOptions) -> Result<Self> {
        Ok(match backend {
            Backend::Cpu => Evaluating::Cpu(CpuEvaluator),
            Backend::Vulkan => {
                let gpu = GpuEvaluator::open(options)?;
                super::common::warn_if_software(gpu.adapter());
                Evaluating::Gpu(CrossChecked::new(gpu))
            }
        })
    }

    fn evaluator(&mut self) -> &mut dyn Evaluator {
        match self {
            Evaluating::Gpu(e) => e,
            Evaluating::Cpu(e) => e,
        }
    }
}

pub fn brdf(args: &BrdfArgs, options: &RendererOptions) -> Result<()> {
    if args.list {
        say!("The default table's materials (kd = 0, ks = 1 show a lobe alone):");
        for spec in brdf_analysis::DEFAULT_SUBJECTS {
            say!("  {spec}");
        }
        say!("The default plot's: {}", PLOT_SUBJECTS.join(", "));
        return Ok(());
    }
    super::common::check_outputs(&[
        ("--json", args.json.as_deref()),
        ("--plot", args.plot.as_deref()),
    ])?;
    let table_wanted =
        !args.materials.is_empty() || (args.fit_blinn.is_none() && args.plot.is_none());
    let settings = args.settings()?;
    let mut backend = Evaluating::new(args.backend, options)?;

    let mut out = String::new();
    let report = if table_wanted {
        let subjects = if args.materials.is_empty() {
            brdf_analysis::default_subjects()
        } else {
            args.materials.clone()
        };
        let bar = super::common::progress_bar(subjects.len() as u64);
        let report =
            brdf_analysis::analyse(backend.evaluator(), &subjects, &settings, &mut |done| {
                bar.set_position(done as u64)
            })?;
        bar.finish_and_clear();
        write_table(&mut out, &report);
        Some(report)
    } else {
        None
    };

    let fit = match args.fit_blinn {
        Some(p) => {
            let incidences = if args.incidences.is_empty() {
                FIT_INCIDENCES
            } else {
                &args.incidences
            };
            let fit =
                brdf_analysis::fit_blinn(backend.evaluator(), p, incidences, args.rings as usize)?;
            write_fit(&mut out, &fit);
            Some(fit)
        }
        None => None,
    };

    let plotted = match &args.plot {
        Some(path) => plot_lobes(args, path, &mut backend, &mut out)?,
        None => Vec::new(),
    };

    let agreement = match &backend {
        Evaluating::Gpu(checked) => {
            let a = checked.agreement();
            writeln!(
                out,
                "\nEvaluated by {}: {} values, the largest difference {:.1e} of a material's peak value.",
                checked.name(),
                a.values,
                a.max_relative_difference
            )
            .ok();
            Some(a)
        }
        Evaluating::Cpu(cpu) => {
            writeln!(out, "\nEvaluated by {}.", cpu.name()).ok();
            None
        }
    };
    say!("{}", out.trim_end());

    if let Some(path) = &args.json {
        let output = Output {
            table: report.as_ref(),
            fit_blinn: fit.as_ref(),
            lobes: plotted,
            agreement,
        };
        let text = serde_json::to_string_pretty(&output).context("cannot encode the JSON")?;
        super::common::write_text(path, &(text + "\n"))?;
    }
    if let Evaluating::Gpu(checked) = &backend {
        super::common::validation_verdict(&checked.inner().validation_log())?;
        let difference = checked.agreement().max_relative_difference;
        if difference > AGREEMENT_TOLERANCE {
            bail!(
                "the renderer's GLSL and the CPU reference disagree: a value differs by {difference:.1e} \
                 of its material's peak (more than {AGREEMENT_TOLERANCE:.0e})"
            );
        }
    }
    Ok(())
}

/// `--plot FILE`: the lobes of the materials (or the default plot's) at
/// `--plot-incidence`, drawn to `path`, listed in `out`, and returned for the JSON.
fn plot_lobes(
    args: &BrdfArgs,
    path: &Path,
    backend: &mut Evaluating,
    out: &mut String,
) -> Result<Vec<PlottedLobe>> {
    let mut plotted = Vec::new();
    if !(0.0..90.0).contains(&args.plot_incidence) {
        bail!(
            "--plot-incidence must be in [0, 90) degrees, not {}",
            args.plot_incidence
        );
    }
    let subjects = if args.materials.is_empty() {
        PLOT_SUBJECTS
            .iter()
            .map(|s| s.parse())
            .collect::<shadelab::Result<Vec<_>>>()?
    } else {
        args.materials.clone()
    };
    let lobes = plot::lobes(backend.evaluator(), &subjects, args.plot_incidence)?;
    plot::plot_svg(&lobes, args.plot_incidence, path)?;
    writeln!(
        out,
        "\nThe lobes at θi = {}° are drawn in {}:",
        args.plot_incidence,
        path.display()
    )
    .ok();
    for lobe in &lobes {
        writeln!(
            out,
            "  {:<55} peak {:.4} at θo = {:.1}°",
            lobe.label,
            lobe.peak(),
            lobe.peak_angle()
        )
        .ok();
        plotted.push(PlottedLobe {
            label: lobe.label.clone(),
            incidence: args.plot_incidence,
            peak: lobe.peak(),
            peak_angle: lobe.peak_angle(),
        });
    }
    Ok(plotted)
}

fn write_table(out: &mut String, report: &Report) {
    let s = &report.settings;
    writeln!(
        out,
        "Directional albedo a(θi) = ∫ f_r(ωi, ωo) cos θo dωo by incidence θi (energy is \
         conserved while a ≤ 1),\nand reciprocity: max |f(ωi, ωo) − f(ωo, ωi)| over {} random \
         pairs, relative to the largest f.\n",
        s.pairs
    )
    .ok();
    let label_width = report
        .rows
        .iter()
        .map(|r| r.label.chars().count())
        .max()
        .unwrap_or(8)
        .max(8);
    let mut header = format!("{:<label_width$}", "material");
    for t in &s.incidences {
        write!(header, " {:>6}", format!("{t}°")).ok();
    }
    write!(
        header,
        "  {:>6}  {:<7} {:>8}  {:<10}",
        "max a", "energy", "recip.", "reciprocal"
    )
    .ok();
    writeln!(out, "{header}").ok();
    for r in &report.rows {
        let mut line = format!("{:<label_width$}", r.label);
        for a in &r.albedo {
            write!(line, " {a:>6.3}").ok();
        }
        write!(
            line,
            "  {:>6.3}  {:<7} {:>8.1e}  {:<10}",
            r.max_albedo,
            if r.energy_conserving { "kept" } else { "MADE" },
            r.reciprocity_relative_error,
            if r.reciprocal { "yes" } else { "NO" }
        )
        .ok();
        writeln!(out, "{}", line.trim_end()).ok();
    }
    writeln!(
        out,
        "\nWhat the lecture says, and what physics says of the models it names, against \
         these numbers:"
    )
    .ok();
    for claim in &report.claims {
        write_claim(out, claim);
    }
}

fn write_claim(out: &mut String, claim: &Claim) {
    let verdict = match claim.holds {
        Some(true) => "holds",
        Some(false) => "DOES NOT HOLD",
        None => "not measured (no such material in the table)",
    };
    writeln!(out, "  [{}] {}: {verdict}", claim.source, claim.statement).ok();
    if !claim.evidence.is_empty() {
        writeln!(out, "      {}", claim.evidence).ok();
    }
}

fn write_fit(out: &mut String, fit: &BlinnFit) {
    writeln!(
        out,
        "\nThe Blinn-Phong exponent q whose highlight ks·(n·h)^q best matches Phong's ks·(r·v)^{} \
         (least squares over the hemisphere):",
        fit.phong_exponent
    )
    .ok();
    writeln!(
        out,
        "  {:>6}  {:>9}  {:>6}  {:>9}",
        "θi", "q", "q / P", "residual"
    )
    .ok();
    for f in &fit.fits {
        writeln!(
            out,
            "  {:>6}  {:>9.2}  {:>6.2}  {:>8.1}%",
            format!("{}°", f.incidence),
            f.exponent,
            f.ratio,
            100.0 * f.relative_residual
        )
        .ok();
    }
    write_claim(out, &fit.claim);
}
