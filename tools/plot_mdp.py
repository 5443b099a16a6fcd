#!/usr/bin/env python3
"""Draws an MDP whose states have 2-D positions: a heat map of a reward, policy arrows and demonstrations.

    /usr/bin/python3 tools/plot_mdp.py --mdp mdp.json --weights weights.json --out reward.png
    /usr/bin/python3 tools/plot_mdp.py --mdp mdp.json --weights true.json --weights learned.json \\
        --policy policy.json --demos demos.csv --out compare.png --title "true and learned reward"

The MDP is an irl-mdp/1 file (docs/formats.md) with an extra top-level key "positions": one
[x, y] per state, in any units (the example gridworld: x = column, y = row, row 0 at the top).
Each state is drawn as a square cell at its position, as wide as the median distance between
neighbouring positions, coloured by R(s) = max_a sum_k w_k phi_k(s, a) over the actions
applicable in s. With two --weights files (say the true and a learned reward) the two heat maps
are drawn side by side, each with its own colour bar, so their shapes can be compared even where
their scales differ.

A policy is drawn as one arrow per state, from the state towards the expected position of its
move: the mean of its successors' positions, weighted by the transition probabilities and, for a
stochastic policy, by pi(a | s). Arrows are drawn at 0.7 of that displacement so that
neighbouring arrows do not touch; arrows of about zero length are left out, and so are terminal
states, which are marked with a ring instead. Demonstrations are drawn as one line per
trajectory, shifted by a small random offset per trajectory so that traces over the same cells
stay apart; a hidden step (empty state cell) leaves a gap, and a dot marks the first observed
state. The y axis is always inverted (y grows downwards, as grid rows do) and the aspect is equal.

Bad input ends with exit status 2 and one line "plot_mdp: ...".
Needs matplotlib and numpy (Debian: python3-matplotlib, python3-numpy).
"""

import argparse
import csv
import json
import math
import sys

try:
    import matplotlib
    import numpy as np
except ImportError as error:
    sys.exit("plot_mdp: %s is not installed for %s; install python3-matplotlib and python3-numpy "
             "(Debian) or run the script with the interpreter that has them (/usr/bin/python3)"
             % (error.name, sys.executable))

matplotlib.use("Agg")
import matplotlib.patheffects  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import PatchCollection  # noqa: E402
from matplotlib.patches import Rectangle  # noqa: E402

DEMO_HEADER = ["agent", "traj", "t", "state", "action"]
ARROW_FRACTION = 0.7    # arrows are drawn at this fraction of the expected displacement
MIN_ARROW = 0.05        # ... and left out below this fraction of a cell
JITTER = 0.18           # largest offset of a trace, as a fraction of a cell
MAX_LABELLED_STATES = 100


class BadInput(Exception):
    """Input that cannot be drawn; the message names the file and what is wrong."""


# ---------------------------------------------------------------------------------------------
# Reading

def load_json(path):
    """The top-level object of the JSON file at path."""
    try:
        with open(path, encoding="utf-8") as stream:
            value = json.load(stream)
    except FileNotFoundError:
        raise BadInput("%s: no such file" % path)
    except OSError as error:
        raise BadInput("%s: cannot read: %s" % (path, error.strerror))
    except UnicodeDecodeError:
        raise BadInput("%s: not valid JSON: not UTF-8 text" % path)
    except json.JSONDecodeError as error:
        raise BadInput("%s: not valid JSON: %s at line %d, column %d"
                       % (path, error.msg, error.lineno, error.colno))
    if not isinstance(value, dict):
        raise BadInput("%s: not valid here: the top level must be a JSON object" % path)
    return value


def is_number(value):
    if not isinstance(value, (int, float)) or isinstance(value, bool):
        return False
    try:
        return math.isfinite(value)
    except OverflowError:  # an integer too large for a float
        return False


def is_integer(value):
    return isinstance(value, int) and not isinstance(value, bool)


def checked_index(value, bound, where, what):
    """value as an index in [0, bound), or BadInput naming where."""
    if not is_integer(value) or not 0 <= value < bound:
        raise BadInput("%s: %r is not a %s (0 to %d)" % (where, value, what, bound - 1))
    return value


def checked_list(value, where, length=None):
    if not isinstance(value, list):
        raise BadInput("%s: must be a list" % where)
    if length is not None and len(value) != length:
        raise BadInput("%s: has %d entries, but there must be %d" % (where, len(value), length))
    return value


class Mdp:
    """What the drawing needs of an irl-mdp/1 file with positions.

    applicable[s, a]: whether a can be taken in s (it has transitions, or s is terminal);
    successor_mean[s, a]: the expected position after taking a in s;
    rows of the feature map as arrays, so that rewards are one pass over them.
    """

    def __init__(self, path):
        data = load_json(path)
        self.path = path
        if data.get("format") != "irl-mdp/1":
            raise BadInput("%s: format: %r, but this is not an irl-mdp/1 file"
                           % (path, data.get("format")))
        for key in ("states", "actions", "features"):
            if not is_integer(data.get(key)) or data[key] < 1:
                raise BadInput("%s: %s: must be a positive integer" % (path, key))
        self.states, self.actions, self.features = data["states"], data["actions"], data["features"]
        S, A, F = self.states, self.actions, self.features

        if "positions" not in data:
            raise BadInput('%s has no "positions"; the MDP needs a top-level key "positions" '
                           'with one [x, y] per state to be drawn' % path)
        positions = checked_list(data["positions"], "%s: positions" % path, S)
        for s, pair in enumerate(positions):
            if not (isinstance(pair, list) and len(pair) == 2 and all(map(is_number, pair))):
                raise BadInput("%s: positions[%d]: must be [x, y], two finite numbers" % (path, s))
        self.positions = np.array(positions, dtype=float)

        terminal = checked_list(data.get("terminal", []), "%s: terminal" % path)
        self.terminal = np.zeros(S, dtype=bool)
        for i, s in enumerate(terminal):
            self.terminal[checked_index(s, S, "%s: terminal[%d]" % (path, i), "state")] = True

        mass = np.zeros((S, A))
        self.successor_mean = np.zeros((S, A, 2))
        for i, row in enumerate(checked_list(data.get("transitions"), "%s: transitions" % path)):
            where = "%s: transitions[%d]" % (path, i)
            if not isinstance(row, list) or len(row) != 4:
                raise BadInput("%s: must be [state, action, next_state, probability]" % where)
            s = checked_index(row[0], S, where + "[0]", "state")
            a = checked_index(row[1], A, where + "[1]", "action")
            n = checked_index(row[2], S, where + "[2]", "state")
            if not is_number(row[3]) or row[3] < 0:
                raise BadInput("%s[3]: %r is not a probability" % (where, row[3]))
            mass[s, a] += row[3]
            self.successor_mean[s, a] += row[3] * self.positions[n]
        moves = mass > 0
        self.successor_mean[moves] /= mass[moves][:, None]
        self.applicable = moves | self.terminal[:, None]
        stuck = np.flatnonzero(~self.applicable.any(axis=1))
        if stuck.size:
            raise BadInput("%s: state %d has no applicable action (no transitions rows)"
                           % (path, stuck[0]))

        rows = checked_list(data.get("feature_map", []), "%s: feature_map" % path)
        self.phi_state = np.zeros(len(rows), dtype=int)
        self.phi_action = np.zeros(len(rows), dtype=int)
        self.phi_feature = np.zeros(len(rows), dtype=int)
        self.phi_value = np.zeros(len(rows))
        for i, row in enumerate(rows):
            where = "%s: feature_map[%d]" % (path, i)
            if not isinstance(row, list) or len(row) != 4:
                raise BadInput("%s: must be [state, action, feature, value]" % where)
            self.phi_state[i] = checked_index(row[0], S, where + "[0]", "state")
            self.phi_action[i] = checked_index(row[1], A, where + "[1]", "action")
            self.phi_feature[i] = checked_index(row[2], F, where + "[2]", "feature")
            if not is_number(row[3]):
                raise BadInput("%s[3]: %r is not a finite number" % (where, row[3]))
            self.phi_value[i] = row[3]

    def state_rewards(self, weights):
        """R(s) = max over the applicable actions a of sum_k w_k phi_k(s, a)."""
        reward = np.zeros((self.states, self.actions))
        np.add.at(reward, (self.phi_state, self.phi_action),
                  self.phi_value * weights[self.phi_feature])
        return np.where(self.applicable, reward, -np.inf).max(axis=1)

    def expected_moves(self, policy):
        """The expected position after one step of policy (an S x A matrix of pi(a | s)) from
        each state, NaN for terminal states, which have no successor."""
        weight = np.where(self.applicable & ~self.terminal[:, None], policy, 0.0)
        total = weight.sum(axis=1)
        target = np.full((self.states, 2), np.nan)
        moving = ~self.terminal
        lost = np.flatnonzero(moving & (total <= 0))
        if lost.size:
            raise BadInput("state %d: the policy takes only actions that are not applicable there"
                           % lost[0])
        target[moving] = (np.einsum("sa,sad->sd", weight, self.successor_mean)[moving]
                          / total[moving, None])
        return target


def read_policy(value, mdp, where):
    """The S x A matrix pi(a | s) of a policy given as one action per state or as rows of pi."""
    rows = checked_list(value, where, mdp.states)
    policy = np.zeros((mdp.states, mdp.actions))
    for s, entry in enumerate(rows):
        if isinstance(entry, list):
            checked_list(entry, "%s[%d]" % (where, s), mdp.actions)
            if not all(is_number(p) and p >= 0 for p in entry) or sum(entry) <= 0:
                raise BadInput("%s[%d]: must be probabilities pi(a | s), not negative and not all 0"
                               % (where, s))
            policy[s] = entry
        else:
            a = checked_index(entry, mdp.actions, "%s[%d]" % (where, s), "action")
            if not mdp.applicable[s, a]:
                raise BadInput("%s[%d]: action %d is not applicable in state %d" % (where, s, a, s))
            policy[s, a] = 1.0
    return policy


class Weights:
    """A weights file: its reward weights and, when it has one, its policy."""

    def __init__(self, path, mdp):
        data = load_json(path)
        self.path = path
        if "weights" not in data:
            raise BadInput('%s: has no "weights"' % path)
        values = checked_list(data["weights"], "%s: weights" % path)
        if len(values) != mdp.features:
            raise BadInput("%s: weights: has %d entries, but %s has %d features"
                           % (path, len(values), mdp.path, mdp.features))
        if not all(map(is_number, values)):
            raise BadInput("%s: weights: must all be finite numbers" % path)
        self.weights = np.array(values, dtype=float)
        self.policy = None
        if data.get("policy") is not None:
            self.policy = read_policy(data["policy"], mdp, "%s: policy" % path)


def read_demos(path, mdp):
    """The trajectories of a demonstrations CSV, in file order, each a list of states with None
    for a hidden step."""
    try:
        with open(path, newline="", encoding="utf-8") as stream:
            rows = list(csv.reader(stream))
    except FileNotFoundError:
        raise BadInput("%s: no such file" % path)
    except OSError as error:
        raise BadInput("%s: cannot read: %s" % (path, error.strerror))
    except (UnicodeDecodeError, csv.Error) as error:
        raise BadInput("%s: not a readable CSV file: %s" % (path, error))
    if not rows or [cell.strip() for cell in rows[0]] != DEMO_HEADER:
        raise BadInput("%s: line 1: the header must be %s, not %s"
                       % (path, ",".join(DEMO_HEADER), ",".join(rows[0]) if rows else "empty"))
    trajectories, key = [], None
    for line, row in enumerate(rows[1:], start=2):
        if not row:
            continue
        if len(row) != len(DEMO_HEADER):
            raise BadInput("%s: line %d: has %d cells, but there must be %d"
                           % (path, line, len(row), len(DEMO_HEADER)))
        cell = row[3].strip()
        if cell == "":
            state = None
        else:
            try:
                state = int(cell)
            except ValueError:
                state = -1
            if not 0 <= state < mdp.states:
                raise BadInput("%s: line %d: state %r is not a state of %s (0 to %d)"
                               % (path, line, cell, mdp.path, mdp.states - 1))
        if (row[0], row[1]) != key:
            key = (row[0], row[1])
            trajectories.append([])
        trajectories[-1].append(state)
    return trajectories


# ---------------------------------------------------------------------------------------------
# Drawing

def cell_size(positions):
    """The median distance from a position to its nearest other position (1 for a single one)."""
    unique = np.unique(positions, axis=0)
    if len(unique) < 2:
        return 1.0
    nearest = np.empty(len(unique))
    for i in range(0, len(unique), 512):   # in blocks, to bound the memory of the distances
        block = unique[i:i + 512]
        distance = np.linalg.norm(block[:, None, :] - unique[None, :, :], axis=2)
        distance[distance == 0] = np.inf
        nearest[i:i + 512] = distance.min(axis=1)
    return float(np.median(nearest))


def draw_cells(ax, fig, mdp, size, reward):
    """Squares at the states' positions, coloured by reward (grey without one)."""
    squares = [Rectangle((x - size / 2, y - size / 2), size, size) for x, y in mdp.positions]
    cells = PatchCollection(squares, edgecolor="white", linewidth=0.6)
    if reward is None:
        cells.set_facecolor("0.85")
    else:
        cells.set_cmap("viridis")
        cells.set_array(reward)
    ax.add_collection(cells)
    if reward is not None:
        bar = fig.colorbar(cells, ax=ax, fraction=0.046, pad=0.03)
        bar.set_label("reward max_a R(s, a)")
    if mdp.states <= MAX_LABELLED_STATES:
        for s, (x, y) in enumerate(mdp.positions):
            ax.text(x - 0.44 * size, y - 0.44 * size, str(s), fontsize=6, ha="left", va="top",
                    color="white", alpha=0.8,
                    path_effects=[matplotlib.patheffects.withStroke(linewidth=1.2, foreground="0.2")])


def draw_policy(ax, mdp, size, policy):
    """An arrow per non-terminal state towards the expected position of its move."""
    target = mdp.expected_moves(policy)
    step = target - mdp.positions
    keep = ~mdp.terminal & (np.linalg.norm(np.nan_to_num(step), axis=1) > MIN_ARROW * size)
    if keep.any():
        ax.quiver(mdp.positions[keep, 0], mdp.positions[keep, 1],
                  step[keep, 0], step[keep, 1], angles="xy", scale_units="xy",
                  scale=1 / ARROW_FRACTION, units="xy", width=0.045 * size,
                  headwidth=3.2, headlength=3.2, headaxislength=2.9,
                  color="white", edgecolor="0.1", linewidth=0.7, zorder=5)


def draw_terminal(ax, mdp, size):
    """A ring on each terminal state."""
    for x, y in mdp.positions[mdp.terminal]:
        ax.add_patch(plt.Circle((x, y), 0.3 * size, fill=False, edgecolor="white",
                                linewidth=2.0, zorder=3,
                                path_effects=[matplotlib.patheffects.withStroke(
                                    linewidth=3.2, foreground="0.15")]))


def draw_demos(ax, mdp, size, trajectories):
    """A jittered line per trajectory, broken at hidden steps, with a dot at its first observed
    state."""
    rng = np.random.default_rng(0)          # the same offsets on every panel and every run
    colours = plt.get_cmap("tab10").colors
    outline = [matplotlib.patheffects.withStroke(linewidth=2.4, foreground="0.1")]
    for i, states in enumerate(trajectories):
        colour = colours[i % len(colours)]
        offset = rng.uniform(-JITTER, JITTER, size=2) * size
        runs, run = [], []
        for state in states + [None]:
            if state is None:
                if run:
                    runs.append(np.array(run))
                run = []
            else:
                run.append(mdp.positions[state] + offset)
        for run in runs:
            ax.plot(run[:, 0], run[:, 1], color=colour, linewidth=1.3, alpha=0.9, zorder=4,
                    solid_capstyle="round", marker="o" if len(run) == 1 else None,
                    markersize=2.5, path_effects=outline)
        if runs:
            ax.plot(*runs[0][0], marker="o", markersize=6, color=colour, markeredgecolor="0.1",
                    markeredgewidth=0.8, zorder=6)


def draw_panel(ax, fig, mdp, size, reward, policy, demos, title):
    draw_cells(ax, fig, mdp, size, reward)
    if policy is not None:
        draw_policy(ax, mdp, size, policy)
    draw_terminal(ax, mdp, size)
    if demos:
        draw_demos(ax, mdp, size, demos)
    low = mdp.positions.min(axis=0) - 0.6 * size
    high = mdp.positions.max(axis=0) + 0.6 * size
    ax.set_xlim(low[0], high[0])
    ax.set_ylim(high[1], low[1])            # inverted: y grows downwards, as rows do
    ax.set_aspect("equal")
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.set_title(title, fontsize=10)


def weights_text(weights):
    if len(weights) > 6:
        return "%d weights" % len(weights)
    return "w = [%s]" % ", ".join("%.3g" % w for w in weights)


def caption(args, mdp, policy_source, shown, total):
    """The line under the picture that says what the marks are."""
    parts = []
    if policy_source:
        parts.append("arrows: expected move under %s (at %g of its length)"
                     % (policy_source, ARROW_FRACTION))
    if args.demos:
        parts.append("lines: %d of %d trajectories of %s, gaps at hidden steps, dot at the "
                     "first observed state" % (shown, total, args.demos))
    if mdp.terminal.any():
        parts.append("rings: terminal states")
    return "; ".join(parts)


def plot(args):
    mdp = Mdp(args.mdp)
    weight_files = [Weights(path, mdp) for path in args.weights]
    policy = None
    if args.policy:
        data = load_json(args.policy)
        if data.get("policy") is None:
            raise BadInput('%s: has no "policy"' % args.policy)
        policy = read_policy(data["policy"], mdp, "%s: policy" % args.policy)
    demos, total = [], 0
    if args.demos:
        demos = read_demos(args.demos, mdp)
        total = len(demos)
        demos = demos[:args.max_traces]

    size = cell_size(mdp.positions)
    panels = weight_files or [None]
    extent = mdp.positions.max(axis=0) - mdp.positions.min(axis=0) + 1.2 * size
    height = 4.6
    width = min(max(height * extent[0] / extent[1], 2.5), 12) + 1.6
    fig, axes = plt.subplots(1, len(panels), figsize=(width * len(panels), height + 0.9),
                             squeeze=False)
    policy_sources = set()
    for ax, panel in zip(axes[0], panels):
        if panel is None:
            reward, title = None, args.mdp
        else:
            reward = mdp.state_rewards(panel.weights)
            title = "%s\n%s" % (panel.path, weights_text(panel.weights))
        shown, shown_from = policy, args.policy
        if shown is not None:
            policy_sources.add(args.policy)
        elif panel is not None and panel.policy is not None:
            shown, shown_from = panel.policy, panel.path
            policy_sources.add("the policy of each weights file" if len(panels) > 1
                               else panel.path)
        try:
            draw_panel(ax, fig, mdp, size, reward, shown, demos, title)
        except BadInput as e:  # a policy the MDP cannot follow: name its file
            raise BadInput("%s: %s" % (shown_from, e))
    if args.title:
        fig.suptitle(args.title, fontsize=12)
    note = caption(args, mdp, ", ".join(sorted(policy_sources)), len(demos), total)
    if note:
        fig.text(0.5, 0.01, note, ha="center", va="bottom", fontsize=7, color="0.3", wrap=True)
    fig.tight_layout(rect=(0, 0.04 if note else 0, 1, 1))
    try:
        fig.savefig(args.out, dpi=150)
    except (OSError, ValueError) as error:
        raise BadInput("%s: cannot write: %s" % (args.out, getattr(error, "strerror", None) or error))
    plt.close(fig)


def main(argv):
    parser = argparse.ArgumentParser(
        prog="plot_mdp", description=__doc__.split("\n\n")[0],
        epilog="Example: plot_mdp.py --mdp mdp.json --weights true.json --weights learned.json "
               "--policy policy.json --demos demos.csv --out compare.png")
    parser.add_argument("--mdp", required=True, metavar="FILE",
                        help='irl-mdp/1 JSON with a top-level "positions": [[x, y], ...], one '
                             'pair per state, in any units; y grows downwards, as rows do')
    parser.add_argument("--weights", action="append", default=[], metavar="FILE",
                        help='{"weights": [...]} (e.g. the true reward, or what irl learn '
                             'printed); repeat once to draw a second panel beside the first. '
                             'Each panel is a heat map of max_a R(s, a) with its own colour bar')
    parser.add_argument("--policy", metavar="FILE",
                        help='{"policy": [a, ...]} or {"policy": [[pi(a|s), ...], ...]} (what '
                             'irl solve prints), drawn as arrows on every panel; without it, a '
                             'panel draws the "policy" of its weights file if it has one')
    parser.add_argument("--demos", metavar="FILE",
                        help="demonstrations CSV (agent,traj,t,state,action; empty cells are "
                             "hidden steps), drawn as lines with gaps at hidden steps")
    parser.add_argument("--max-traces", type=int, default=20, metavar="N",
                        help="draw at most the first N trajectories of --demos (default 20)")
    parser.add_argument("--out", required=True, metavar="FILE.png",
                        help="the picture to write (PNG; other matplotlib formats by extension)")
    parser.add_argument("--title", metavar="TEXT", help="a title over the whole picture")
    args = parser.parse_args(argv)
    if len(args.weights) > 2:
        parser.error("--weights: at most 2 files, got %d" % len(args.weights))
    if args.max_traces < 0:
        parser.error("--max-traces: must not be negative")
    try:
        plot(args)
    except BadInput as error:
        print("plot_mdp: %s" % error, file=sys.stderr)
        return 2
    print("plot_mdp: wrote %s" % args.out, file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
