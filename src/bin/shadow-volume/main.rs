//! The `shadow-volume` command-line tool.
//!
//! The usage is written once, in [`COMMANDS`] (`shadow-volume help` prints
//! it; `tests/cli.rs` checks the README's command table against it).
//!
//! Errors are one line on stderr and a non-zero exit code (1 for a bad
//! input file, 2 for a bad command line).
//!
//! This file holds the dispatch; each command lives in its own module, and
//! `args` holds what several of them share.

use std::process::ExitCode;

use lexopt::prelude::*;

mod args;
mod budget;
mod generate;
mod inspect;
mod progress;
mod repair;
mod techniques;
mod validate;
mod verify;
mod volume;

/// Each command's usage, as `COMMAND --help` prints it.
const COMMANDS: [(&str, &str); 6] = [
    (
        "inspect",
        "shadow-volume inspect MESH [--weld exact|DISTANCE] [--json]
    the topology report of a mesh (OBJ, glTF, GLB)",
    ),
    (
        "volume",
        "shadow-volume volume [MESH] [--light X,Y,Z,W] [--precision fast|f64|exact]
      [--scheme auto|closed|robust] [--caps auto|none|both] [--out FILE.obj] [--json]
      [--repair [--weld DISTANCE]] [--gpu-mesh]
    builds and verifies a shadow volume (the built-in torus without MESH);
    --gpu-mesh: also the static edge-quad mesh for shader extrusion (gpu_* keys),
    its emulated extrusion checked; --out then writes that mesh",
    ),
    (
        "verify",
        "shadow-volume verify VOLUME.obj [--json]
    re-verifies a volume from its OBJ file; exit code 1 if it is not watertight",
    ),
    (
        "validate",
        "shadow-volume validate [MESH ...] [--light X,Y,Z,W]... [--spot X,Y,Z:DX,DY,DZ:ANGLE_DEG[:RANGE]]...
      [--camera EYE:TARGET:FOVY[:UP]]
      [--size WxH] [--method auto|zpass|zfail] [--precision fast|f64|exact]
      [--scheme auto|closed|robust] [--soft N [--soft-radius R]] [--shadow-map SIZE]
      [--out DIR] [--json] [--allow-mismatch] [--quiet] [--repair [--weld DISTANCE]]
      [--path cpu|gpu|compute] [--technique list|all|NAME[:SETTING]]... [--world-space]
      [--cull none|scissor|clamp]
    renders on the GPU and checks every pixel's stencil against the CPU truth;
    --technique also measures shadow maps, PCF, projective textures, id maps,
    jittered soft shadows against the same truth (--technique list names them);
    exit code 1 when a light has mismatches outside the boundary band
    (--allow-mismatch: report them and exit 0); progress on stderr unless --quiet;
    --path: volumes built by the CPU (default), the vertex shader from a static
    edge mesh (gpu), or compute shaders (compute; use --precision fast to match);
    --spot adds a spot light (a half-angle in degrees, an optional range), lit
    only inside its cone; far from the world's origin the scene is drawn camera-relative (render_origin
    in the JSON), --world-space draws it in world coordinates;
    --cull: how much of each volume is drawn (default clamp: cut beyond the last
    object its shadow can fall on; volume_fragments in the JSON: the fill of
    whole volumes and of those drawn)",
    ),
    (
        "repair",
        "shadow-volume repair MESH --out FIXED.obj [--weld DISTANCE] [--json]
    welds, drops degenerate and duplicate faces, orients, fills holes; reports every change",
    ),
    (
        "generate",
        "shadow-volume generate DIR
    writes the procedural meshes of data/ into DIR",
    ),
];

/// The top-level usage: every command's.
fn usage() -> String {
    let mut u = String::from("usage:\n");
    for (_, text) in COMMANDS {
        u.push_str("  ");
        u.push_str(&text.replace('\n', "\n  "));
        u.push('\n');
    }
    u.push_str("  shadow-volume --version\n  shadow-volume COMMAND --help");
    u
}

/// A failure with its exit code.
pub(crate) struct Failure {
    code: u8,
    message: String,
}

impl Failure {
    /// A bad command line: exit code 2, with a pointer to the usage text.
    pub(crate) fn usage(message: impl std::fmt::Display) -> Self {
        Self {
            code: 2,
            message: format!("{message} (see 'shadow-volume help')"),
        }
    }
    /// A bad input file (or one that cannot be written): exit code 1.
    pub(crate) fn input(message: impl std::fmt::Display) -> Self {
        Self {
            code: 1,
            message: message.to_string(),
        }
    }
}

impl From<lexopt::Error> for Failure {
    fn from(e: lexopt::Error) -> Self {
        Self::usage(e)
    }
}

fn main() -> ExitCode {
    // only the GPU command needs a runtime folder
    let runtime = (std::env::args_os().nth(1).as_deref() == Some("validate".as_ref()))
        .then(private_runtime_dir)
        .flatten();
    // A panic is a bug; still, the user gets one line, not a backtrace.
    std::panic::set_hook(Box::new(|info| {
        eprintln!("shadow-volume: internal error: {info}");
    }));
    let code = match std::panic::catch_unwind(run) {
        Ok(Ok(())) => ExitCode::SUCCESS,
        Ok(Err(f)) => {
            eprintln!("shadow-volume: {}", f.message);
            ExitCode::from(f.code)
        }
        Err(_) => ExitCode::from(101),
    };
    if let Some(dir) = runtime {
        // empty unless a driver left something: then it stays, private
        std::fs::remove_dir(dir).ok();
    }
    code
}

/// Mesa's window-system code prints "error: XDG_RUNTIME_DIR is invalid or
/// not set in the environment." when the variable is missing, although a
/// headless renderer needs no window system. For the commands that use the
/// GPU, and only when the variable is not an existing absolute folder, it
/// is pointed at a folder made for this run: a fresh name in the temporary
/// folder, created with mode 0700 by one `mkdir` (which fails on anything
/// already there, planted folders and links included), so nobody else can
/// have placed or can enter it. Removed again at exit. Runs before any
/// thread starts.
fn private_runtime_dir() -> Option<std::path::PathBuf> {
    let valid = std::env::var_os("XDG_RUNTIME_DIR")
        .map(std::path::PathBuf::from)
        .is_some_and(|p| p.is_absolute() && p.is_dir());
    if valid {
        return None;
    }
    let dir = fresh_private_dir(&std::env::temp_dir())?;
    // single-threaded here: nothing else reads the environment yet
    std::env::set_var("XDG_RUNTIME_DIR", &dir);
    Some(dir)
}

/// A folder made for this run inside `parent`: a new name, created by one
/// `mkdir` with mode 0700; `None` if that keeps failing.
fn fresh_private_dir(parent: &std::path::Path) -> Option<std::path::PathBuf> {
    let seed = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos());
    for attempt in 0..16u32 {
        let dir = parent.join(format!(
            "shadow-volume-runtime-{}-{:x}",
            std::process::id(),
            seed.wrapping_add(u128::from(attempt) * 0x9E37_79B9)
        ));
        let mut builder = std::fs::DirBuilder::new();
        #[cfg(unix)]
        {
            use std::os::unix::fs::DirBuilderExt;
            builder.mode(0o700);
        }
        match builder.create(&dir) {
            Ok(()) => return Some(dir),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
            Err(_) => return None,
        }
    }
    None
}

fn run() -> Result<(), Failure> {
    let args: Vec<std::ffi::OsString> = std::env::args_os().skip(1).collect();
    // `COMMAND --help` / `-h` anywhere after the command: its usage
    if let Some(cmd) = args.first().and_then(|a| a.to_str()) {
        if let Some((_, text)) = COMMANDS.iter().find(|(name, _)| *name == cmd) {
            if args[1..].iter().any(|a| a == "--help" || a == "-h") {
                println!("usage: {text}");
                return Ok(());
            }
        }
    }
    let mut parser = lexopt::Parser::from_args(args);
    let command = match parser.next()? {
        Some(Value(cmd)) => cmd.string()?,
        Some(Long("help") | Short('h')) => {
            println!("{}", usage());
            return Ok(());
        }
        // no command is a bad command line: the usage, on stderr, exit 2
        None => {
            return Err(Failure {
                code: 2,
                message: format!("no command given\n{}", usage()),
            })
        }
        Some(Long("version") | Short('V')) => {
            println!("shadow-volume {}", env!("CARGO_PKG_VERSION"));
            return Ok(());
        }
        Some(other) => return Err(other.unexpected().into()),
    };
    match command.as_str() {
        "inspect" => inspect::inspect(&mut parser),
        "volume" => volume::volume(&mut parser),
        "verify" => verify::verify(&mut parser),
        "validate" => validate::validate(&mut parser),
        "repair" => repair::repair(&mut parser),
        "generate" => generate::generate(&mut parser),
        "help" => {
            println!("{}", usage());
            Ok(())
        }
        other => Err(Failure::usage(format!("unknown command '{other}'"))),
    }
}

#[cfg(all(test, unix))]
mod tests {
    use std::os::unix::fs::PermissionsExt;

    /// The runtime folder is new, private and never a planted one (the
    /// old code took `TMP/shadow-volume-runtime-$USER` whatever was there).
    #[test]
    fn the_runtime_folder_is_fresh_and_private() {
        let tmp = std::env::temp_dir().join(format!("sv-runtime-unit-{}", std::process::id()));
        std::fs::create_dir_all(&tmp).unwrap();
        let planted = tmp.join("shadow-volume-runtime-user");
        std::fs::create_dir_all(&planted).unwrap();
        std::fs::set_permissions(&planted, std::fs::Permissions::from_mode(0o777)).unwrap();
        let a = super::fresh_private_dir(&tmp).unwrap();
        let b = super::fresh_private_dir(&tmp).unwrap();
        assert_ne!(a, planted);
        assert_ne!(a, b, "a new folder each time");
        for d in [&a, &b] {
            assert_eq!(d.parent(), Some(tmp.as_path()));
            let meta = std::fs::symlink_metadata(d).unwrap();
            assert!(meta.is_dir());
            assert_eq!(meta.permissions().mode() & 0o777, 0o700, "{}", d.display());
        }
        std::fs::remove_dir_all(&tmp).ok();
    }
}
