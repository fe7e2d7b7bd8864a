"""The platforms an FMU carries a binary for, and the cross builds of the others.

The machine's own platform (linux64; darwin64 on a Mac, not tested by this project) is
the crate's own release build. The cross builds use Debian's own Rust (`rustc-web`,
`cargo-web`), not the rustup toolchain that builds the machine's own:
- win64, for `x86_64-pc-windows-gnu`, linked by mingw-w64. Its standard library is
  compiled for Windows from Debian's source of it (`rust-web-src`; cargo's
  `-Zbuild-std`, which a stable compiler allows under RUSTC_BOOTSTRAP), because no
  package of the registries this project reaches carries a precompiled one.
- aarch64 Linux, for `aarch64-unknown-linux-gnu`, with Debian's precompiled standard
  library for arm64 (`libstd-rust-web-dev:arm64`) and the aarch64 cross gcc; run under
  qemu-user in the tests. FMI 2.0 names no folder for it (its `linux64` is x86-64's), so
  only the FMI 3.0 FMUs carry it (`aarch64-linux`).

What they compile is kept in a cache outside the work tree, so that only the first
build on a machine compiles the dependencies (and Windows' standard library).

Where the tools are missing, the build installs them with apt-get when it runs as root
(as CI does) and says so; otherwise the platform is left out, with the reason.
"""

import os
import pathlib
import platform
import shutil
import subprocess
import sys
from dataclasses import dataclass

from .paths import ROOT

DEBIAN_RUSTC = pathlib.Path("/usr/bin/rustc")
DEBIAN_CARGO = pathlib.Path("/usr/bin/cargo")
# Debian's compiler and its cargo, the common part of every cross build.
COMPILER_PACKAGES = ["rustc-web", "cargo-web"]
WINDOWS_LINKER = "x86_64-w64-mingw32-gcc"
WINDOWS_TARGET = "x86_64-pc-windows-gnu"
AARCH64_LINKER = "aarch64-linux-gnu-gcc"
AARCH64_TARGET = "aarch64-unknown-linux-gnu"
# Wine runs the Windows binaries in the tests, qemu the aarch64 ones
# (tests/python/test_platforms.py).
WINE_PACKAGES = ["wine64", "wine"]
WINE_PROGRAMS = ["wine64", "/usr/lib/wine/wine64", "wine"]
QEMU_AARCH64 = "qemu-aarch64"
# The aarch64 C library's root, for qemu-user (-L) and the tests' driver.
AARCH64_SYSROOT = pathlib.Path("/usr/aarch64-linux-gnu")


@dataclass(frozen=True)
class Platform:
    name: str  # its name for --platforms: the FMI 2.0 folder under binaries/ where it has one
    suffix: str  # the binary's file suffix
    cargo_library: str  # the library's name as cargo writes it
    fmi3: str  # the FMI 3.0 platform tuple, its folder under binaries/
    fmi2: bool = True  # whether FMI 2.0 has a folder for it


LINUX64 = Platform("linux64", ".so", "libcooperrider_bogie.so", "x86_64-linux")
DARWIN64 = Platform("darwin64", ".dylib", "libcooperrider_bogie.dylib",
                    "aarch64-darwin" if platform.machine() == "arm64" else "x86_64-darwin")
WIN64 = Platform("win64", ".dll", "cooperrider_bogie.dll", "x86_64-windows")
# FMI 2.0's linux64 is x86-64's: an aarch64 Linux binary goes into the FMI 3.0 FMUs only.
AARCH64_LINUX = Platform("aarch64-linux", ".so", "libcooperrider_bogie.so", "aarch64-linux",
                         fmi2=False)
PLATFORMS = {p.name: p for p in (LINUX64, DARWIN64, WIN64, AARCH64_LINUX)}


def native() -> Platform:
    """This machine's own platform: the release build's."""
    return DARWIN64 if sys.platform == "darwin" else LINUX64


class Unavailable(Exception):
    """A platform's binary cannot be built here: why."""


@dataclass(frozen=True)
class CrossTarget:
    """One cross build: its target, what it needs and how cargo is told."""
    triple: str
    linker: str
    packages: tuple  # Debian's packages beside the compiler's
    build_std: bool  # the standard library compiled from its source
    rustflags: str = ""
    foreign_architecture: str = ""  # dpkg's, for a package of another architecture
    c_library: pathlib.Path = None  # a file of the target's C library the link needs

    def missing(self):
        """What this build lacks on this machine, each with its package."""
        missing = []
        version = _debian_rustc_version()
        if version is None or version < (1, 85) or not DEBIAN_CARGO.is_file():
            missing.append("Debian's Rust compiler and cargo (rustc-web, cargo-web)")
        library = pathlib.Path("/usr/lib/rustlib")
        if self.build_std and not (library / "src" / "rust" / "library" / "std").is_dir():
            missing.append("the standard library's source (rust-web-src)")
        if not self.build_std and not (library / self.triple / "lib").is_dir():
            missing.append(f"the standard library for {self.triple} "
                           f"(libstd-rust-web-dev:{self.foreign_architecture})")
        if shutil.which(self.linker) is None:
            missing.append(f"the linker {self.linker} ({self.linker_package()})")
        if self.c_library is not None and not self.c_library.is_file():
            missing.append(f"the C library for {self.triple} ({self.packages[-1]})")
        return missing

    def linker_package(self):
        return next(p for p in self.packages if p.startswith("gcc-"))

    def cache(self) -> pathlib.Path:
        """Its cargo target folder: kept across clones and runs."""
        base = os.environ.get("XDG_CACHE_HOME") or pathlib.Path.home() / ".cache"
        return pathlib.Path(base) / "cooperrider-bogie" / self.triple

    def environment(self):
        """Debian's compiler, not the rustup one that builds the machine's own
        platform, and none of the variables an outer cargo run may have set."""
        env = {k: v for k, v in os.environ.items()
               if not (k.startswith("CARGO_") and k != "CARGO_HOME") and k not in
               ("RUSTUP_TOOLCHAIN", "RUSTC", "RUSTDOC", "RUSTFLAGS", "RUSTC_WRAPPER")}
        key = self.triple.upper().replace("-", "_")
        env.update({
            "RUSTC": str(DEBIAN_RUSTC),
            "RUSTDOC": str(DEBIAN_RUSTC.with_name("rustdoc")),
            f"CARGO_TARGET_{key}_LINKER": self.linker,
            "CARGO_TARGET_DIR": str(self.cache()),
        })
        if self.build_std:
            env["RUSTC_BOOTSTRAP"] = "1"  # -Zbuild-std on a stable compiler (module text)
        if self.rustflags:
            env[f"CARGO_TARGET_{key}_RUSTFLAGS"] = self.rustflags
        return env

    def build(self, what, product, say) -> pathlib.Path:
        """`cargo build --release` of `what` (cargo's arguments); returns `product`'s
        path in the cache. Raises Unavailable when the tools are missing and cannot be
        installed, or when the build fails."""
        install([self], say)
        self.cache().mkdir(parents=True, exist_ok=True)
        command = [str(DEBIAN_CARGO), "build", "--release", *what, "--target", self.triple]
        if self.build_std:
            command.append("-Zbuild-std=std,panic_unwind")
        done = subprocess.run(command, cwd=ROOT, env=self.environment())
        if done.returncode != 0:
            raise Unavailable(f"the {self.triple} build failed (`{' '.join(command)}`, exit "
                              f"{done.returncode})")
        path = self.cache() / self.triple / "release" / product
        if not path.is_file():
            raise Unavailable(f"the {self.triple} build wrote no {path}")
        return path


WINDOWS = CrossTarget(WINDOWS_TARGET, WINDOWS_LINKER, ("rust-web-src", "gcc-mingw-w64-x86-64"),
                      build_std=True,
                      # No link time in the DLL's header: the same sources give the same bytes.
                      rustflags="-C link-arg=-Wl,--no-insert-timestamp")
AARCH64 = CrossTarget(AARCH64_TARGET, AARCH64_LINKER,
                      ("libstd-rust-web-dev:arm64", "gcc-aarch64-linux-gnu", "libc6-dev-arm64-cross"),
                      build_std=False, foreign_architecture="arm64",
                      c_library=AARCH64_SYSROOT / "lib" / "crti.o")


def _debian_rustc_version():
    try:
        out = subprocess.run([str(DEBIAN_RUSTC), "--version"], capture_output=True, text=True,
                             check=True).stdout
        return tuple(int(x) for x in out.split()[1].split(".")[:2])
    except (OSError, subprocess.CalledProcessError, IndexError, ValueError):
        return None


def missing_windows_tools():
    """What the Windows build lacks on this machine, each with its package."""
    return WINDOWS.missing()


def wine_program():
    """Wine's launcher of 64-bit programs, or None."""
    return next((found for found in map(shutil.which, WINE_PROGRAMS) if found), None)


def missing_runners():
    """The programs that run the cross builds' binaries in the tests and are missing,
    each with its packages."""
    runners = [("Wine (wine64)", WINE_PACKAGES, wine_program()),
               (f"{QEMU_AARCH64} (qemu-user)", ["qemu-user"], shutil.which(QEMU_AARCH64))]
    return [(what, packages) for what, packages, found in runners if found is None]


def install(targets, say, runners=False):
    """Installs what the cross builds of `targets` need (and, with `runners`, Wine and
    qemu-user, which run their binaries in the tests) with apt-get when this runs as
    root; raises Unavailable with the reason when it cannot."""
    if not sys.platform.startswith("linux"):
        raise Unavailable("the cross builds run on Linux (Debian's packages)")
    missing, packages, architectures = [], [], []
    for target in targets:
        lacks = target.missing()
        if lacks:
            missing += [m for m in lacks if m not in missing]
            packages += [p for p in (*COMPILER_PACKAGES, *target.packages) if p not in packages]
            if target.foreign_architecture:
                architectures.append(target.foreign_architecture)
    for what, its_packages in (missing_runners() if runners else []):
        missing.append(what)
        packages += its_packages
    if not missing:
        return
    if os.geteuid() != 0 or shutil.which("apt-get") is None:
        raise Unavailable("missing " + "; ".join(missing) + " (as root, `apt-get install "
                          + " ".join(packages) + "` brings them"
                          + "".join(f", after `dpkg --add-architecture {a}`" for a in architectures)
                          + ")")
    say("installing the cross builds' tools: apt-get install " + " ".join(packages))
    env = dict(os.environ, DEBIAN_FRONTEND="noninteractive")
    commands = [["dpkg", "--add-architecture", a] for a in architectures]
    commands += [["apt-get", "update", "-q"],
                 ["apt-get", "install", "-y", "-q", "--no-install-recommends", *packages]]
    for command in commands:
        done = subprocess.run(command, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                              text=True)
        if done.returncode != 0:
            tail = done.stderr.strip().splitlines()[-1:] or ["no message"]
            raise Unavailable(f"`{' '.join(command)}` failed: {tail[0]}")
    still = [m for t in targets for m in t.missing()]
    still += [what for what, _ in (missing_runners() if runners else [])]
    if still:
        raise Unavailable("still missing after apt-get: " + "; ".join(still))


def install_windows_tools(say, wine=False):
    """The Windows build's tools (and, with `wine`, the test runners), as `install`."""
    install([WINDOWS], say, runners=wine)


def build_windows_library(say) -> pathlib.Path:
    """Builds the FMI library for win64 and returns the DLL; raises Unavailable when the
    tools are missing and cannot be installed, or when the build fails."""
    say(f"building the win64 library (cargo build --target {WINDOWS_TARGET}; the first build "
        f"on a machine compiles the standard library too; cache {WINDOWS.cache()})")
    return WINDOWS.build(["--lib"], WIN64.cargo_library, say)


def build_windows_command_line(say) -> pathlib.Path:
    """Builds `bogie.exe`, the command line for Windows, as `build_windows_library`."""
    return WINDOWS.build(["--bin", "bogie"], "bogie.exe", say)


def build_aarch64_library(say) -> pathlib.Path:
    """Builds the FMI library for aarch64 Linux (for the FMI 3.0 FMUs: no FMI 2.0 folder
    takes it) and returns the shared object, as `build_windows_library`."""
    say(f"building the aarch64-linux library (cargo build --target {AARCH64_TARGET}; "
        f"cache {AARCH64.cache()})")
    return AARCH64.build(["--lib"], AARCH64_LINUX.cargo_library, say)


def main():
    """`python -m cooperrider_bogie.platforms`: installs the cross builds' tools, Wine
    and qemu-user for the test suite (scripts/test); without them it says what the suite
    will report as not run, and exits 0."""
    def say(message):
        print(f"platforms: {message}", flush=True)
    try:
        install([WINDOWS, AARCH64], say, runners=True)
    except Unavailable as e:
        say(f"the cross builds and their tests will not run: {e}")


if __name__ == "__main__":
    main()
