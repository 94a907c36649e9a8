"""The figure gallery: one table of every figure the example scripts draw, used twice.

* As an MkDocs hook (``hooks:`` in mkdocs.yml): replaces the ``<!-- gallery -->`` marker of
  docs/gallery.md by one section per script, with the command that draws its figures and the
  figure itself where it has been drawn (docs/gallery/img/, gitignored), a note otherwise, so
  ``mkdocs build --strict`` passes on a clean clone. It warns (an error under ``--strict``) when
  an example script is in neither table below, or a listed figure name appears nowhere in the
  script or the library code it calls.
* Also a hook for every page: a link to a script in examples/ (``../examples/NAME.py``, right
  when the Markdown is read in the repository) points on the site to the script's gallery
  section, and ``../examples/`` or its README to the gallery page.
* As a script (``make gallery``): ``python docs/hooks/gallery.py [--all] [--only STEM ...]``
  runs the quick commands (``--all``: the long ones too) one after the other and reports, per
  script, its wall and CPU time and any listed figure it did not write (anew).
"""
from __future__ import annotations

import logging
import os
import posixpath
import re
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
IMG = "gallery/img"                       # relative to docs/
MARKER = "<!-- gallery -->"
log = logging.getLogger("mkdocs.hooks.gallery")


@dataclass(frozen=True)
class Example:
    script: str                           # file in examples/
    args: str                             # command-line arguments; {out} is the figure folder
    figures: tuple                        # (file name, caption) pairs
    about: str = ""
    long: bool = False                    # not run by `make gallery` (only with --all)

    @property
    def stem(self):
        return self.script.removesuffix(".py")

    def argv(self):
        return self.args.format(out=f"docs/{IMG}/{self.stem}").split()

    def command(self):
        return " ".join(["MPLBACKEND=Agg .venv/bin/python", f"examples/{self.script}", *self.argv()])


EXAMPLES = (
    Example("compass_gait_passive.py", "--out {out}", (
        ("snapshots.png", "stick figures of the first passive steps (cf. Sobotka Fig. 3.5)"),
        ("phase_portrait.png", "α–α̇ and β–β̇ in stance-leg coordinates, impacts dashed (cf. Fig. 3.6)"),
        ("convergence.png", "|z_k − z*| per step against the predicted rate max|λ|^k"),
        ("walk.gif", "the walk animated")),
        "The passive compass gait on a 0.0525 rad slope: its limit cycle and a perturbed walk."),
    Example("hybrid_bouncing_ball.py", "--out {out}", (
        ("height.png", "height against time through the bounces up to the Zeno point"),),
        "A minimal `HybridSystem`: a ball with restitution e."),
    Example("compass_gait_terrain.py", "--out {out}", (
        ("terrain_and_push.png", "the compass gait on steps and slopes, and a push"),),
        "Terrain and pushes for the compass gait."),
    Example("compass_gait_fig3_5_snapshots.py", "--out {out}", (
        ("fig3_5_snapshots.png", "Sobotka Fig. 3.5: planned steps at A = 0.2, 0.4, 0.6 rad, ω = 4.5 rad/s"),),
        "The actuated compass gait planned as the BVP of Sobotka 3.3. About 30 s."),
    Example("compass_gait_fig3_6_details.py", "--out {out}", (
        ("fig3_6_details.png", "Sobotka Fig. 3.6: phase plots, contact force R_y and swing-foot height"),),
        "The same three planned steps in detail. About 30 s."),
    Example("compass_gait_fig4_5_4_6_maps.py", "--quick --workers 2 --out {out}", (
        ("fig4_5_stability.png", "Sobotka Fig. 4.5 on the 3 × 3 quick grid: stable, unstable, infeasible"),
        ("fig4_6_speed.png", "Sobotka Fig. 4.6 on the quick grid: walking speed")),
        "Stability maps of the planned compass gait; without `--quick` the full 10 × 10 grid."),
    Example("monoped_planning.py", "--out {out}", (
        ("fig_3_8.png", "Sobotka Fig. 3.8: both one-phase solutions at (A, ω) = (0.05, 7)"),
        ("fig_3_10.png", "Sobotka Fig. 3.10: the two-phase motion at (0.2, 5) and its ZMP")),
        "The monoped's planning problems of Sobotka 3.4."),
    Example("monoped_type1_vs_type2.py", "--out {out}", (
        ("fig_4_9.png", "Sobotka Fig. 4.9: type-1 and type-2 motions at (0.05, 5.5)"),),
        "Type-1 and type-2 rocking motions and their stability."),
    Example("monoped_zero_dynamics.py", "--out {out}", (
        ("fig_5_4.png", "Sobotka Fig. 5.4: the ZMP-held zero dynamics on either edge"),
        ("fig_5_5.png", "Sobotka Fig. 5.5: switched bounded orbits"),
        ("fig_5_6.png", "Sobotka Fig. 5.6: the admissible region bounded by the separatrices")),
        "ZMP zero dynamics of the monoped (Sobotka 5.3.4)."),
    Example("monoped_zmp_switching.py", "{out}", (
        ("fig5_5_switching.png", "Sobotka Fig. 5.5 (right) in closed loop: the ZMP switched between the foot edges"),),
        "The monoped under ZMP control switching between its foot edges at β = π/2. About 20 s."),
    Example("monoped_animation.py", "--out {out}", (
        ("snapshots.png", "the rocking monoped, snapshot series"),
        ("rocking.gif", "the rocking monoped animated")),
        "The rocking monoped simulated in the hybrid model."),
    Example("monoped_stability_maps.py",
            "--out {out} --workers 2 --A-values 0.05:0.15:0.05 --omega-values 5:7:1", (
                ("map_type2.png", "Sobotka Fig. 4.8 on a 3 × 3 grid: type-2 one-phase solutions"),
                ("map_support.png", "Sobotka Fig. 4.10 on a 3 × 3 grid: the two-phase problem"),
                ("fig_4_11.png", "Sobotka Fig. 4.11: stable-support share and maximum tilt against max|λ|")),
            "Monoped stability maps on a small grid (the two-phase map takes minutes even there); the "
            "thesis grid is the default (about 90 s per map on 2 workers).", long=True),
    Example("rimless_wheel.py", "--out {out}", (
        ("phase_portrait.png", "θ̇ over θ of every step, converging to the cycle"),
        ("convergence.png", "|w_k − w*| against k with the predicted rate λ^k")),
        "The rimless wheel against its closed form."),
    Example("three_link_walker.py", "--out {out}", (
        ("phase_portrait.png", "θ–θ̇ of the hybrid zero dynamics, the full-model run on top"),
        ("joints.png", "q1, q2, q3 and the hip torques against time"),
        ("snapshots.png", "stick figures of the simulated walk")),
        "The three-link walker with a torso and its virtual-constraint gait."),
    Example("three_link_transverse.py", "--out {out}", (
        ("section_errors.png", "section error per step under the periodic Riccati controller, with |λ|^k"),),
        "The three-link walker stabilised through the transverse room. About 20 s."),
    Example("gymnast_model.py", "--out {out}", (
        ("gymnast_poses.png", "stick figures flat (x_d = 1) and on the toe (x_d = 2)"),
        ("gymnast_push.png", "a push at the hip that tilts the foot")),
        "The gymnast's modes and transitions (Sobotka Fig. 2.15)."),
    Example("gymnast_hop.py", "--out {out} --fast", (
        ("gymnast_hop_snapshots.png", "a periodic hop, stick figures every 0.25 s (as Sobotka Fig. 3.14)"),),
        "A periodic hop with its Poincaré eigenvalues. About 40 s; `--gif` adds `gymnast_hop.gif`."),
    Example("gymnast_switch.py", "--out {out}", (
        ("gymnast_switch.png", "switching between preplanned gaits while walking (as Sobotka Fig. 4.15)"),),
        "Gait switching with the thesis's rule between the feasible gaits of our model. About 10 s."),
    Example("gymnast_walking.py", "--out {out}", (
        ("fig_3_13_slow.png", "Sobotka Fig. 3.13: the slow walking gait"),
        ("fig_3_13_fast.png", "Sobotka Fig. 3.13: the fast walking gait")),
        "The gymnast's walking BVP of Sobotka 3.5 (in progress).", long=True),
    Example("gymnast_stability_map.py",
            "--out {out} --workers 2 --A-values 0.4:0.64:0.12 --omega-values 1.5:2.5:0.5", (
                ("fig_4_13.png", "Sobotka Fig. 4.13 on a small grid: stability of gymnast walking"),
                ("fig_4_14.png", "Sobotka Fig. 4.14 on a small grid")),
            "The gymnast's stability map at B = 0.4 rad (in progress).", long=True),
    Example("humanoid_push.py", "{out}", (
        ("fig5_2_zmp.png", "Sobotka Fig. 5.2: the ZMP with and without ZMP invariance control"),
        ("fig5_3_snapshots.png", "Sobotka Fig. 5.3: the pushed humanoid, snapshots")),
        "The humanoid balancing on one leg, pushed twice (Sobotka 5.3.3). About two minutes.", long=True),
    Example("semiquad_appendix_a.py", "--out {out}", (
        ("phase_portraits.png", "θ–θ̇ of the 2nd-order energy long and velocity small gaits"),),
        "Every gait of Hareide's Appendix A."),
    Example("semiquad_gaits.py", "--out {out} --no-gif", (
        ("phase_portraits.png", "θ–θ̇ of every shipped gait, one panel per step length"),
        ("torques_2-energy-short.png", "τ1…τ4 over one cycle of the first gait"),
        ("snapshots_2-energy-short.png", "stick figures over one cycle of the full model")),
        "The 24 shipped physical SemiQuad gaits; without `--no-gif` also `cycle_<name>.gif`."),
    Example("semiquad_errors.py", "--out {out}", (
        ("fig9_phase_portraits.png", "θ–θ̇ for the δ runs (cf. Hareide Fig. 9)"),
        ("fig10_configuration.png", "the posture after the first cycle for δ = 0.05 (Fig. 10)"),
        ("fig11_joints.png", "q2…q5 against time with the q2/q5 offsets (Fig. 11)"),
        ("fig12_phase_portrait.png", "θ–θ̇ with the q2/q5 offsets (Fig. 12)"),
        ("error_growth.png", "|x_k − x*| against the cycle k")),
        "Hareide chapter 7: the full model from the exact start and with the errors of 7.2."),
    Example("semiquad_transverse.py", "--out {out}", (
        ("transverse_coordinates_2-energy-medium.png", "the transverse coordinates along the gait (Hareide ch. 8)"),
        ("transverse_constant_v_2-energy-medium.png", "a constant transverse input (cf. Hareide Fig. 21)")),
        "Transverse linearisation of a SemiQuad gait."),
    Example("semiquad_zero_dynamics.py", "--quick --out {out}", (
        ("zero_dynamics_gains_2-energy-medium.png", "max|λ| against the tracking gain: the high-gain limit"),),
        "The HZD return maps under three re-entry rules; `--quick`: two gains instead of four."),
    Example("semiquad_stabilize.py", "--out {out} --no-margins --cycles 8", (
        ("semiquad_stabilize.png", "section error per cycle under each controller"),),
        "The stabilised gaits (Hareide ch. 9).", long=True),
    Example("semiquad_robustness.py", "--studies theta-dot configuration --workers 2 --out {out}", (
        ("fig_theta_dot.png", "θ̇0 margins (cf. Hareide Figs. 26–38)"),
        ("fig_configuration.png", "configuration deviations")),
        "Robustness studies of Hareide ch. 10; every study (`--studies` omitted) takes tens of minutes.",
        long=True),
)

NO_FIGURES = {
    "engine_speed.py": "prints the engine's fast paths against the previous ones",
    "contact_models.py": "prints the compliant and time-stepping walks beside the rigid cycle",
    "semiquad_design_all.py": "rebuilds the gait library (JSON)",
    "semiquad_redesign.py": "rebuilds the friction-constrained library (JSON)",
    "gymnast_parameters.py": "prints how the gymnast's walking depends on the unprinted parameters (a table)",
}


def _check_coverage():
    """Warn about example scripts the tables miss and figure names found nowhere in the code."""
    listed = {e.script for e in EXAMPLES} | set(NO_FIGURES)
    for path in sorted((ROOT / "examples").glob("*.py")):
        if path.name not in listed:
            log.warning("gallery: examples/%s is not in docs/hooks/gallery.py (EXAMPLES or NO_FIGURES)", path.name)
    library = "\n".join(p.read_text(encoding="utf-8") for p in (ROOT / "src" / "leggedhybrid").rglob("*.py"))
    for e in EXAMPLES:
        source = ROOT / "examples" / e.script
        if not source.exists():
            log.warning("gallery: examples/%s is listed but does not exist", e.script)
            continue
        text = source.read_text(encoding="utf-8")
        for name, _ in e.figures:
            # the whole name, or for a name made from a template (f"torques_{name}.png") a head ending in _
            base, corpus = name.rsplit(".", 1)[0], text + library
            parts = base.split("_")
            if base not in corpus and not any("_".join(parts[:k]) + "_" in corpus for k in range(1, len(parts))):
                log.warning("gallery: %s of examples/%s is not a name the script or the library writes",
                            name, e.script)


def _section(e: Example, docs_dir: Path) -> str:
    lines = [f"## `{e.script}` {{ #{e.stem} }}", "", e.about, "", "```bash", e.command(), "```", ""]
    if e.long:
        lines += ["*Long: not run by `make gallery`; `make gallery GALLERY_ARGS=--all` runs it.*", ""]
    for name, caption in e.figures:
        rel = f"{IMG}/{e.stem}/{name}"
        if (docs_dir / rel).exists():
            lines += [f"![{caption}]({rel})", "", f"`{name}`: {caption}", ""]
        else:
            lines += [f"- `{name}`: {caption} *(not drawn in this build: `make gallery`)*"]
    return "\n".join(lines) + "\n"


_LINK = re.compile(r"\]\(([^)\s#]+)(#[^)\s]*)?\)")


def _site_link(src_uri: str, target: str, anchor):
    """The site's target for a Markdown link from page src_uri, or None to keep the link."""
    if "://" in target:
        return None
    path = posixpath.normpath(posixpath.join(posixpath.dirname(src_uri), target))
    if not path.startswith("../examples"):
        return None
    name = posixpath.basename(path)
    stems = {e.script: e.stem for e in EXAMPLES}
    where = ("#" + stems[name]) if name in stems else "#no-figure" if name in NO_FIGURES else ""
    return posixpath.relpath("gallery.md", posixpath.dirname(src_uri) or ".") + where


def on_page_markdown(markdown, page, config, files):
    """MkDocs hook: examples links to the gallery on every page; fill the gallery page."""
    def repl(m):
        new = _site_link(page.file.src_uri, m.group(1), m.group(2))
        return m.group(0) if new is None else f"]({new})"
    markdown = _LINK.sub(repl, markdown)
    if page.file.src_uri != "gallery.md" or MARKER not in markdown:
        return markdown
    _check_coverage()
    docs_dir = Path(config["docs_dir"])
    body = "\n".join(_section(e, docs_dir) for e in EXAMPLES)
    body += "\n## Scripts that draw no figure { #no-figure }\n\n" + "\n".join(
        f"- `{s}`: {what}" for s, what in sorted(NO_FIGURES.items())) + "\n"
    return markdown.replace(MARKER, body)


def _children_cpu() -> float:
    import resource
    ru = resource.getrusage(resource.RUSAGE_CHILDREN)
    return ru.ru_utime + ru.ru_stime


def main(argv=None) -> int:
    import argparse
    ap = argparse.ArgumentParser(description="Draw the gallery's figures into docs/gallery/img/.")
    ap.add_argument("--all", action="store_true", help="also the long scripts (minutes each)")
    ap.add_argument("--only", nargs="+", metavar="STEM", help="only these scripts (names without .py)")
    args = ap.parse_args(argv)
    chosen = [e for e in EXAMPLES if (args.all or not e.long) and (not args.only or e.stem in args.only)]
    if args.only and len({e.stem for e in chosen}) != len(set(args.only)):
        known = sorted(e.stem for e in EXAMPLES)
        ap.error(f"--only: unknown or long (add --all) script among {args.only}; known: {known}")
    env = dict(os.environ, MPLBACKEND="Agg")
    failed, start, cpu0 = [], time.perf_counter(), _children_cpu()
    for e in chosen:
        cmd = [sys.executable, f"examples/{e.script}", *e.argv()]
        print(f"[gallery] {e.command()}", flush=True)
        t0, c0, stamp = time.perf_counter(), _children_cpu(), time.time() - 1
        r = subprocess.run(cmd, cwd=ROOT, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        wall, cpu = time.perf_counter() - t0, _children_cpu() - c0
        folder = ROOT / "docs" / IMG / e.stem
        missing = [n for n, _ in e.figures if not (folder / n).exists() or (folder / n).stat().st_mtime < stamp]
        if r.returncode or missing:
            failed.append(e.script)
            tail = "\n".join(r.stderr.strip().splitlines()[-5:])
            print(f"[gallery]   FAILED (exit {r.returncode}, missing {missing}) after {wall:.0f} s\n{tail}", flush=True)
        else:
            print(f"[gallery]   {len(e.figures)} figure(s) in {wall:.0f} s ({cpu:.0f} s CPU)", flush=True)
    print(f"[gallery] {len(chosen) - len(failed)} of {len(chosen)} scripts drew their figures in "
          f"{time.perf_counter() - start:.0f} s ({_children_cpu() - cpu0:.0f} s CPU)"
          + (f"; failed: {', '.join(failed)}" if failed else ""))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
