#!/usr/bin/python3
"""Runs the commands a Markdown document shows and checks what they print.

    check_doc_commands.py DOC WORK_DIR [--path DIR]... [--link NAME=TARGET]... [--min N]
                          [--block-after HEADING] [--setup COMMAND] [--update]

Every line of a fenced code block that starts with "$ " is a command: it is run with bash, in
order, in WORK_DIR (emptied first), with each --path DIR put in front of PATH and each --link
NAME=TARGET made a symbolic link in WORK_DIR (then --setup COMMAND runs there). The lines after a command, up to the next command or
the end of the block, are what it prints (standard output, then standard error, as a terminal
shows them); the command must succeed and print the same lines, where

  - numbers agree to a relative 1e-6, and a zero must be a zero (the text between them must
    match exactly);
  - times ("seconds": x, "in x s") are not compared, and progress lines ending in "(x s)",
    whose number depends on the machine's speed, are left out on both sides.

With --block-after HEADING, the document has no "$ " lines to check there: every line of the
first code block after the line HEADING is a command, which must succeed (its output is not
compared). Fails with the first difference, naming the document's line.
"""
import argparse
import os
import re
import shutil
import subprocess
import sys

NUMBER = r"-?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
PROGRESS = re.compile(r"\(" + NUMBER + r" s\)$")


def masked(line):
    line = re.sub(r'("seconds": )' + NUMBER, r"\1T", line)
    return re.sub(r"\bin " + NUMBER + r" s\b", "in T s", line)


def same_line(expected, actual):
    expected, actual = masked(expected), masked(actual)
    if re.sub(NUMBER, "#", expected) != re.sub(NUMBER, "#", actual):
        return False
    for e, a in zip(re.findall(NUMBER, expected), re.findall(NUMBER, actual)):
        x, y = float(e), float(a)
        if (x == 0.0 or y == 0.0) and x != y:  # a zero is shown exactly
            return False
        if abs(x - y) > 1e-6 * max(abs(x), abs(y)):
            return False
    return True


def kept(lines):
    return [l for l in lines if not PROGRESS.search(l)]


def commands_with_output(text):
    """[(line number, command, [expected lines])] of every "$ " line in a fenced block."""
    out, inside, current = [], False, None
    for number, line in enumerate(text.splitlines(), 1):
        if line.startswith("```"):
            inside = not inside
            current = None
            continue
        if not inside:
            continue
        if line.startswith("$ "):
            current = (number, line[2:], [])
            out.append(current)
        elif current is not None:
            current[2].append(line)
    return out


def block_after(text, heading):
    lines = text.splitlines()
    if heading not in lines:
        sys.exit(f"no line '{heading}' in the document")
    start = lines.index(heading)
    block, inside = [], False
    for number, line in enumerate(lines[start:], start + 1):
        if line.startswith("```"):
            if inside:
                return block
            inside = True
            continue
        if inside and line.strip():
            block.append((number, line, None))
    sys.exit(f"no code block after '{heading}'")


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("doc")
    parser.add_argument("work")
    parser.add_argument("--path", action="append", default=[])
    parser.add_argument("--link", action="append", default=[])
    parser.add_argument("--min", type=int, default=1)
    parser.add_argument("--block-after")
    parser.add_argument("--setup", help="a command run in WORK_DIR, after the links, before the document's")
    parser.add_argument("--update", action="store_true",
                        help="write what the commands print into the document instead of checking it")
    args = parser.parse_args()
    text = open(args.doc, encoding="utf-8").read()
    steps = block_after(text, args.block_after) if args.block_after else commands_with_output(text)
    if len(steps) < args.min:
        sys.exit(f"{args.doc}: only {len(steps)} commands found, expected at least {args.min}")
    shutil.rmtree(args.work, ignore_errors=True)
    os.makedirs(args.work)
    for link in args.link:
        name, target = link.split("=", 1)
        os.makedirs(os.path.dirname(os.path.join(args.work, name)) or args.work, exist_ok=True)
        os.symlink(target, os.path.join(args.work, name))
    env = dict(os.environ)
    env["PATH"] = os.pathsep.join(args.path + [env.get("PATH", "")])
    if args.setup:
        run = subprocess.run(["bash", "-c", args.setup], cwd=args.work, env=env, capture_output=True, text=True)
        if run.returncode != 0:
            sys.exit(f"setup `{args.setup}` failed with status {run.returncode}:\n{run.stdout}{run.stderr}")
    # One shell for the whole document, so that a variable set on one line is seen on the next.
    script = []
    for number, command, expected in steps:
        script.append((number, command, expected))
    shell_state = os.path.join(args.work, ".doc_env")
    checked = 0
    updates = {}
    for number, command, expected in script:
        # The command's own status is the script's: a failure anywhere in a pipeline counts, and
        # `a && b` fails when either does.
        wrapped = (f"[ -f {shell_state} ] && source {shell_state}\nset -o pipefail\n{command}\n"
                   f"status=$?\ndeclare -p > {shell_state}.new 2>/dev/null\nexit $status")
        run = subprocess.run(["bash", "-c", wrapped], cwd=args.work, env=env, capture_output=True, text=True)
        if os.path.exists(shell_state + ".new"):
            # keep only plain variables the document set (not bash's read-only ones)
            with open(shell_state + ".new") as f:
                lines = [l for l in f if re.match(r"declare -- [a-z_][a-z_0-9]*=", l)]
            with open(shell_state, "w") as f:
                f.writelines(lines)
            os.remove(shell_state + ".new")
        where = f"{args.doc}:{number}"
        if run.returncode != 0:
            sys.exit(f"{where}: `{command}` failed with status {run.returncode}:\n{run.stdout}{run.stderr}")
        if expected is None:
            print(f"ok  {where}: {command}")
            continue
        if args.update:
            updates[number] = (len(expected), (run.stdout + run.stderr).splitlines())
            continue
        actual = kept((run.stdout + run.stderr).splitlines())
        want = kept(expected)
        if len(actual) != len(want) or not all(same_line(e, a) for e, a in zip(want, actual)):
            sys.exit(f"{where}: `{command}` printed\n  " + "\n  ".join(actual) +
                     "\nwhere the document shows\n  " + "\n  ".join(want))
        checked += len(want)
        print(f"ok  {where}: {command}")
    if args.update:
        lines = text.splitlines()
        for number in sorted(updates, reverse=True):
            count, new = updates[number]
            lines[number:number + count] = new
        open(args.doc, "w", encoding="utf-8").write("\n".join(lines) + "\n")
        print(f"{args.doc}: the output of {len(updates)} commands written")
        return
    print(f"{args.doc}: {len(script)} commands ran as shown, {checked} lines of output checked")


if __name__ == "__main__":
    main()
