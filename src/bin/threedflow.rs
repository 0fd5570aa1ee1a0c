//! `threedflow`: the command-line shell over the engine (summarize, info, synth).

#[cfg(not(target_arch = "wasm32"))]
mod cli {
    use clap::{Parser, Subcommand};
    use std::fmt::Write as _;
    use std::io::IsTerminal;
    use std::path::PathBuf;
    use threedflow::flow::Session;
    use threedflow::flow::{Control, CostKind, Progress, Summary, Weights};
    use threedflow::io::bundle::{self, Precision};
    use threedflow::io::{read_session, summary_json, ImportSummary, Limits, Source};
    use threedflow::words::count;

    #[derive(Parser)]
    #[command(
        name = "threedflow",
        version,
        about = "Summarize a recorded 3D-modelling session (3DFlow)"
    )]
    struct Cli {
        #[command(subcommand)]
        cmd: Cmd,
    }

    #[derive(clap::Args)]
    struct Input {
        /// A .zip of snapshots, a folder of them, or a .3dflow bundle.
        session: PathBuf,
        /// Most MiB the archive may inflate to in all (zip-bomb guard).
        #[arg(long, default_value_t = 32768)]
        max_inflated_mib: u64,
        /// Most MiB one entry (snapshot) may inflate to (zip-bomb guard).
        #[arg(long, default_value_t = 1024)]
        max_entry_mib: u64,
    }

    #[derive(Subcommand)]
    enum Cmd {
        /// Summarize a session and write summary.json (merges, levels and the replay
        /// order of every level; the same file the page exports).
        Summarize {
            #[command(flatten)]
            input: Input,
            /// Output file.
            #[arg(short, long, default_value = "summary.json")]
            output: PathBuf,
            /// Cost weights w0,w1,w2,w3 for St,Dt,Sx,Dx.
            #[arg(long, default_value = "2,1,4,14", value_parser = parse_weights)]
            weights: Weights,
            /// The cost's spatial term: paper (Dx, the least distance between the
            /// changes) or localized (Dc, the distance between their centres; docs/COST.md).
            #[arg(long, default_value = "paper", value_parser = parse_cost)]
            cost: CostKind,
        },
        /// How well the summary groups the work: for its levels of k steps of edits and
        /// for k uniform runs of the recording, the dispersion, spread and changed area
        /// (docs/QUALITY.md), and summary ÷ uniform (below 1: the summary is more local).
        Quality {
            #[command(flatten)]
            input: Input,
            /// The numbers of steps of edits to compare.
            #[arg(long, default_value = "6,8,16,32", value_delimiter = ',')]
            steps: Vec<usize>,
            /// Cost weights w0,w1,w2,w3 for St,Dt,Sx,Dx.
            #[arg(long, default_value = "2,1,4,14", value_parser = parse_weights)]
            weights: Weights,
            /// The cost's spatial term: paper or localized (docs/COST.md).
            #[arg(long, default_value = "paper", value_parser = parse_cost)]
            cost: CostKind,
        },
        /// Write a .3dflow bundle: the session's distinct faces, its deltas, its summary and
        /// its sidecars' annotations in one file that the page opens without reading,
        /// diffing or summarizing.
        Bundle {
            #[command(flatten)]
            input: Input,
            /// Output file.
            #[arg(short, long)]
            output: PathBuf,
            /// Cost weights w0,w1,w2,w3 for St,Dt,Sx,Dx.
            #[arg(long, default_value = "2,1,4,14", value_parser = parse_weights)]
            weights: Weights,
            /// The cost's spatial term: paper or localized (docs/COST.md).
            #[arg(long, default_value = "paper", value_parser = parse_cost)]
            cost: CostKind,
            /// Keep every position's f32 bits (else 16 bits per axis over the model's
            /// box, far below a pixel, and a smaller file).
            #[arg(long)]
            exact: bool,
            /// The view the bundle opens at: a deep link's fragment, e.g. "level=5&step=2".
            #[arg(long, default_value = "")]
            view: String,
        },
        /// Read and diff a session without summarizing: import report and per-delta counts.
        Info {
            #[command(flatten)]
            input: Input,
        },
        /// Collect every committed version of one mesh file (renames followed) into a
        /// session zip; identical consecutive versions are skipped and reported.
        FromGit {
            /// The repository (any folder inside it).
            repo: PathBuf,
            /// The mesh file's path relative to the repository root, as of now.
            path: String,
            /// Output zip.
            #[arg(short, long)]
            output: PathBuf,
        },
        /// Write the Blender recorder add-on as the zip to install from Blender's
        /// Preferences > Add-ons > Install.
        Addon {
            /// Output zip.
            #[arg(short, long, default_value = "threedflow_recorder.zip")]
            output: PathBuf,
        },
        /// Write a seeded synthetic session as a zip of OBJ (or binary PLY) + JSON sidecars.
        Synth {
            /// Output zip.
            #[arg(short, long)]
            output: PathBuf,
            /// Seed.
            #[arg(long, default_value_t = 1)]
            seed: u64,
            /// Base grid resolution.
            #[arg(long, default_value_t = 24)]
            grid: usize,
            /// Number of edits.
            #[arg(long, default_value_t = 40)]
            edits: usize,
            /// Sculpting only (else every edit kind).
            #[arg(long)]
            sculpt: bool,
            /// Sculpting in bursts on this many separate parts of the model.
            #[arg(long)]
            parts: Option<usize>,
            /// With --parts: strokes a burst.
            #[arg(long, default_value_t = 6)]
            burst: usize,
            /// Snapshots as binary PLY, as the Blender recorder writes them (else OBJ).
            #[arg(long)]
            ply: bool,
        },
    }

    fn parse_cost(s: &str) -> Result<CostKind, String> {
        CostKind::from_name(s).ok_or_else(|| format!("'{s}': the cost is paper or localized"))
    }

    fn parse_weights(s: &str) -> Result<Weights, String> {
        let v: Vec<f64> = s
            .split(',')
            .map(|t| {
                t.trim()
                    .parse::<f64>()
                    .map_err(|_| format!("'{t}' is not a number"))
            })
            .collect::<Result<_, _>>()?;
        let w: [f64; 4] = v
            .clone()
            .try_into()
            .map_err(|_| format!("give four weights like 2,1,4,14 (got {})", v.len()))?;
        let w = Weights(w);
        w.validate().map_err(|e| e.to_string())?;
        Ok(w)
    }

    fn open(input: &Input) -> Result<Source, String> {
        let total_bytes = input.max_inflated_mib << 20;
        let limits = Limits {
            total_bytes,
            entry_bytes: (input.max_entry_mib << 20).min(total_bytes),
        };
        Source::open(&input.session)
            .map(|s| s.with_limits(limits))
            .map_err(|e| e.to_string())
    }

    /// A session read from a zip, a folder or a bundle.
    struct Read {
        session: Session,
        import: ImportSummary,
        name: String,
    }

    /// Reads the input: a .3dflow bundle is decoded (no diffing), anything else read and
    /// diffed snapshot by snapshot.
    fn read(input: &Input, pb: &Option<indicatif::ProgressBar>) -> Result<Read, String> {
        let path = &input.session;
        let mut head = [0u8; 8];
        let is_bundle = std::fs::File::open(path)
            .and_then(|mut f| std::io::Read::read_exact(&mut f, &mut head))
            .is_ok()
            && bundle::is_bundle(&head);
        if is_bundle {
            let bytes = std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?;
            let name = path
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
            let b = bundle::decode(&name, &bytes, input.max_inflated_mib << 20)
                .map_err(|e| e.to_string())?;
            return Ok(Read {
                session: b.session,
                import: ImportSummary::default(),
                name,
            });
        }
        let mut src = open(input)?;
        let (session, import) =
            read_session(&mut src, &mut control(pb)).map_err(|e| e.to_string())?;
        Ok(Read {
            session,
            import,
            name: src.name().to_string(),
        })
    }

    fn control(bar: &Option<indicatif::ProgressBar>) -> Control<'_> {
        Control::new(
            move |p: Progress| {
                if let Some(b) = bar {
                    b.set_message(p.phase.label());
                    b.set_length(p.total.max(1));
                    b.set_position(p.done);
                }
            },
            None,
        )
    }

    fn bar() -> Option<indicatif::ProgressBar> {
        if !std::io::stderr().is_terminal() {
            return None;
        }
        let b = indicatif::ProgressBar::new(1);
        if let Ok(style) =
            indicatif::ProgressStyle::with_template("{msg:30} [{bar:40}] {pos}/{len} {eta}")
        {
            b.set_style(style.progress_chars("=> "));
        }
        Some(b)
    }

    pub fn main() -> Result<(), String> {
        let cli = Cli::parse();
        match cli.cmd {
            Cmd::Summarize {
                input,
                output,
                weights,
                cost,
            } => {
                let pb = bar();
                let t0 = web_time::Instant::now();
                let session = read(&input, &pb)?.session;
                let t1 = t0.elapsed();
                let summary = Summary::compute_with(&session, weights, cost, &mut control(&pb))
                    .map_err(|e| e.to_string())?;
                if let Some(b) = &pb {
                    b.finish_and_clear();
                }
                let json = summary_json::to_json(&session, &summary);
                std::fs::write(&output, json).map_err(|e| format!("{}: {e}", output.display()))?;
                eprintln!(
                    "{}, {}: read+diff {:.2} s, summarize {:.2} s; wrote {}",
                    count(session.num_deltas(), "snapshot"),
                    count(summary.merges.len(), "merge"),
                    t1.as_secs_f64(),
                    (t0.elapsed() - t1).as_secs_f64(),
                    output.display()
                );
            }
            Cmd::Quality {
                input,
                steps,
                weights,
                cost,
            } => {
                let pb = bar();
                let Read { session, name, .. } = read(&input, &pb)?;
                let t0 = web_time::Instant::now();
                let summary = Summary::compute_with(&session, weights, cost, &mut control(&pb))
                    .map_err(|e| e.to_string())?;
                let secs = t0.elapsed().as_secs_f64();
                if let Some(b) = &pb {
                    b.finish_and_clear();
                }
                let edits = session.num_deltas().saturating_sub(1);
                let mut out = String::new();
                let _ = writeln!(
                    out,
                    "{}: {}; summary (cost {}, weights {:?}, {secs:.2} s) against uniform runs, normalized units",
                    name,
                    count(edits, "edit"),
                    cost.name(),
                    weights.0
                );
                let _ = writeln!(
                    out,
                    "{:>5}  {:>21}  {:>21}  {:>21}",
                    "steps", "dispersion (ratio)", "spread (ratio)", "changed area (ratio)"
                );
                for k in steps {
                    if k == 0 || k > edits {
                        let _ = writeln!(out, "{k:>5}  (the session has {})", count(edits, "edit"));
                        continue;
                    }
                    let q = threedflow::flow::quality::quality(&session, &summary.levels, k);
                    let r = q.ratios();
                    let cell = |a: f64, b: f64, r: Option<f64>| {
                        format!(
                            "{a:.4}/{b:.4} ({})",
                            r.map_or("-".to_string(), |r| format!("{r:.2}"))
                        )
                    };
                    let _ = writeln!(
                        out,
                        "{:>5}  {:>21}  {:>21}  {:>21}",
                        q.k,
                        cell(q.summary.dispersion, q.uniform.dispersion, r[0]),
                        cell(q.summary.spread, q.uniform.spread, r[1]),
                        cell(q.summary.area, q.uniform.area, r[2]),
                    );
                }
                print_out(&out)?;
            }
            Cmd::Bundle {
                input,
                output,
                weights,
                cost,
                exact,
                view,
            } => {
                let pb = bar();
                let t0 = web_time::Instant::now();
                let Read { session, name, .. } = read(&input, &pb)?;
                let summary = Summary::compute_with(&session, weights, cost, &mut control(&pb))
                    .map_err(|e| e.to_string())?;
                if let Some(b) = &pb {
                    b.finish_and_clear();
                }
                let json = summary_json::to_json(&session, &summary);
                let precision = if exact {
                    Precision::Exact
                } else {
                    Precision::Quantized16
                };
                let bytes = bundle::encode(&name, &session, &json, &view, precision)?;
                // A temporary name first: a failed write never leaves half a bundle.
                let tmp = output.with_extension("3dflow.partial");
                std::fs::write(&tmp, &bytes)
                    .and_then(|()| std::fs::rename(&tmp, &output))
                    .map_err(|e| format!("{}: {e}", output.display()))?;
                let input_bytes = std::fs::metadata(&input.session)
                    .ok()
                    .filter(|m| m.is_file())
                    .map(|m| m.len());
                eprintln!(
                    "{}: wrote {} ({} bytes{}) in {:.2} s",
                    name,
                    output.display(),
                    bytes.len(),
                    input_bytes
                        .map(|z| format!(
                            ", {:.1} % of the input's {z}",
                            100.0 * bytes.len() as f64 / z as f64
                        ))
                        .unwrap_or_default(),
                    t0.elapsed().as_secs_f64()
                );
            }
            Cmd::Info { input } => {
                let pb = bar();
                let Read {
                    session,
                    import,
                    name,
                } = read(&input, &pb)?;
                if let Some(b) = &pb {
                    b.finish_and_clear();
                }
                let mut out = String::new();
                let _ = writeln!(
                    out,
                    "{}: {}, {}, {}, {}",
                    name,
                    count(session.num_deltas(), "snapshot"),
                    count(session.num_faces(), "distinct face"),
                    count(session.num_instances(), "face instance"),
                    if session.num_vertices() == 1 {
                        "1 vertex".to_string()
                    } else {
                        format!("{} vertices", session.num_vertices())
                    }
                );
                let _ = writeln!(
                    out,
                    "{:>5}  {:<40} {:>9} {:>9} {:>9} {:>9}  tool",
                    "delta", "snapshot", "faces", "dropped", "added", "deleted"
                );
                for (i, r) in session.snapshots.iter().enumerate() {
                    let tool = r
                        .annotation
                        .as_ref()
                        .and_then(|a| a.tool.clone())
                        .unwrap_or_default();
                    let _ = writeln!(
                        out,
                        "{:>5}  {:<40} {:>9} {:>9} {:>9} {:>9}  {}",
                        i,
                        r.name,
                        r.faces,
                        r.dropped_degenerate,
                        session.added(i).len(),
                        session.deleted(i).len(),
                        tool
                    );
                    for w in &r.warnings {
                        let _ = writeln!(out, "       warning: {w}");
                    }
                }
                for s in &import.skipped {
                    let _ = writeln!(out, "skipped (not a mesh or sidecar): {s}");
                }
                for s in &import.orphan_sidecars {
                    let _ = writeln!(out, "skipped (sidecar without a snapshot): {s}");
                }
                print_out(&out)?;
            }
            Cmd::FromGit { repo, path, output } => {
                // Write to a temporary name first: a failed run never leaves a half zip.
                let tmp = output.with_extension("zip.partial");
                let f =
                    std::fs::File::create(&tmp).map_err(|e| format!("{}: {e}", tmp.display()))?;
                let report = match threedflow::io::git_history::from_git(
                    &repo,
                    &path,
                    std::io::BufWriter::new(f),
                ) {
                    Ok(r) => r,
                    Err(e) => {
                        let _ = std::fs::remove_file(&tmp);
                        return Err(e);
                    }
                };
                std::fs::rename(&tmp, &output).map_err(|e| format!("{}: {e}", output.display()))?;
                for v in &report.skipped_identical {
                    eprintln!(
                        "skipped {} ({}): identical to the previous version",
                        &v.commit[..v.commit.len().min(12)],
                        v.subject
                    );
                }
                eprintln!(
                    "wrote {} with {} of {path}",
                    output.display(),
                    count(report.written.len(), "version")
                );
            }
            Cmd::Addon { output } => {
                let tmp = output.with_extension("zip.partial");
                std::fs::write(&tmp, threedflow::io::addon::addon_zip())
                    .and_then(|()| std::fs::rename(&tmp, &output))
                    .map_err(|e| format!("{}: {e}", output.display()))?;
                eprintln!(
                    "wrote {}: in Blender, Edit > Preferences > Add-ons > Install, pick it, enable \"3DFlow session recorder\"",
                    output.display()
                );
            }
            Cmd::Synth {
                output,
                seed,
                grid,
                edits,
                sculpt,
                parts,
                burst,
                ply,
            } => {
                use threedflow::synth::{write_zip_as, Generator, SnapshotFormat, SynthConfig};
                let cfg = if let Some(p) = parts {
                    SynthConfig::parts(seed, grid, edits, p, burst)
                } else if sculpt {
                    SynthConfig::sculpt(seed, grid, edits, grid * grid / 20 + 1)
                } else {
                    SynthConfig::mixed(seed, grid, edits)
                };
                let f = std::fs::File::create(&output)
                    .map_err(|e| format!("{}: {e}", output.display()))?;
                let format = if ply {
                    SnapshotFormat::Ply
                } else {
                    SnapshotFormat::Obj
                };
                write_zip_as(Generator::new(cfg), std::io::BufWriter::new(f), format)
                    .map_err(|e| format!("{}: {e}", output.display()))?;
                eprintln!("wrote {}", output.display());
            }
        }
        Ok(())
    }

    /// Writes to stdout; a reader that stopped reading (`| head`) is not an error.
    fn print_out(text: &str) -> Result<(), String> {
        use std::io::Write as _;
        let mut stdout = std::io::stdout().lock();
        match stdout
            .write_all(text.as_bytes())
            .and_then(|()| stdout.flush())
        {
            Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => {
                Err(format!("cannot write to standard output: {e}"))
            }
            _ => Ok(()),
        }
    }
}

#[cfg(not(target_arch = "wasm32"))]
fn main() -> std::process::ExitCode {
    match cli::main() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}

#[cfg(target_arch = "wasm32")]
fn main() {}
