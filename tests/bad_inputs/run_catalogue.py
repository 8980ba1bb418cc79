#!/usr/bin/env python3
"""Runs the catalogue of bad inputs (tests/bad_inputs/catalogue.tsv) against sgcal.

Usage: run_catalogue.py SGCAL WORKDIR

Each row is one bad input: a name, the expected exit code, words the error
message must contain, a kind and its arguments (tab-separated):

  scene-edit   FIND  REPLACE             examples/deltalab.yaml with FIND (literal, first) replaced; `scene validate`
  scene-text   TEXT                      a scene file of TEXT (\\n for new lines); `scene validate`
  obs-edit     PATH  JSON                the fixture observations with PATH (a.b.0.c) set to JSON ("DELETE" removes it); `calibrate`
  frame-edit   PATH  JSON                the fixture dataset with frame 0's truth JSON edited; `detect`
  manifest-edit PATH JSON                the fixture dataset with manifest.json edited; `detect`
  cli          ARGS...                   sgcal ARGS, with {fx} the fixtures folder and {case} the case's folder

For every case it also checks that the inputs are unchanged (SHA-256 of every
fixture and of the source tree's test data and examples) and that nothing was
written outside the case's own folder (the command runs there). Exits 1 with
one line per failing case; prints 'N passed, M failed'.
"""
import copy
import hashlib
import json
import os
import shutil
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))


def sha_tree(paths):
    out = {}
    for top in paths:
        for d, _, files in os.walk(top):
            for f in files:
                p = os.path.join(d, f)
                if os.path.islink(p) or not os.path.isfile(p):
                    continue
                with open(p, 'rb') as fh:
                    out[p] = hashlib.sha256(fh.read()).hexdigest()
    return out


def listing(top, skip):
    out = set()
    for d, dirs, files in os.walk(top):
        if os.path.abspath(d).startswith(skip):
            continue
        for f in files + dirs:
            p = os.path.join(d, f)
            if os.path.abspath(p).startswith(skip):
                continue
            out.add(p)
    return out


def set_path(obj, path, value):
    keys = path.split('.')
    cur = obj
    for k in keys[:-1]:
        cur = cur[int(k)] if isinstance(cur, list) else cur[k]
    last = keys[-1]
    if isinstance(cur, list):
        if value == 'DELETE':
            del cur[int(last)]
        else:
            cur[int(last)] = value
    else:
        if value == 'DELETE':
            cur.pop(last, None)
        else:
            cur[last] = value


def parse_value(text):
    if text == 'DELETE':
        return text
    if text.startswith('DEEP'):  # DEEPn: n nested arrays, spliced in as text by dump()
        return '__DEEP_' + text[4:] + '__'
    return json.loads(text)


def dump(obj, fh):
    """json.dump, with '__DEEP_n__' strings written as n nested arrays (too deep for Python's json)."""
    text = json.dumps(obj)
    while '"__DEEP_' in text:
        i = text.index('"__DEEP_')
        j = text.index('__"', i + 8)
        n = int(text[i + 8:j])
        text = text[:i] + '[' * n + ']' * n + text[j + 3:]
    fh.write(text)


def main():
    sgcal, work = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
    shutil.rmtree(work, ignore_errors=True)
    fx = os.path.join(work, 'fixtures')
    cases_dir = os.path.join(work, 'cases')
    os.makedirs(fx)
    os.makedirs(cases_dir)
    small = os.path.join(ROOT, 'tests', 'data', 'small-run.yaml')
    run = lambda args: subprocess.run([sgcal, '-q'] + args, cwd=fx, capture_output=True, text=True, check=True)
    run(['render', '--scene', small, '--shading', 'flat', '--samples', '1', '--out', os.path.join(fx, 'ds')])
    run(['simulate', '--trials', '1', '--readings', 'deg', '--out', os.path.join(fx, 'sim'),
         '--save-observations', os.path.join(fx, 'simobs')])
    shutil.copy(os.path.join(fx, 'simobs', 'deg', 'trial_000', 'observations.json'), os.path.join(fx, 'obs.json'))
    shutil.copy(small, os.path.join(fx, 'scene.yaml'))
    with open(os.path.join(fx, 'notes.txt'), 'w') as fh:
        fh.write('a file that is not sgcal output\n')
    os.makedirs(os.path.join(fx, 'userdir'))
    with open(os.path.join(fx, 'userdir', 'thesis.tex'), 'w') as fh:
        fh.write('precious\n')
    with open(os.path.join(ROOT, 'examples', 'deltalab.yaml')) as fh:
        base_scene = fh.read()
    with open(os.path.join(fx, 'obs.json')) as fh:
        base_obs = json.load(fh)
    with open(os.path.join(fx, 'ds', 'manifest.json')) as fh:
        base_manifest = json.load(fh)
    first_truth = base_manifest['frames'][0]['truth']
    with open(os.path.join(fx, 'ds', first_truth)) as fh:
        base_truth = json.load(fh)

    watched = [fx, os.path.join(ROOT, 'tests', 'data'), os.path.join(ROOT, 'examples')]
    before = sha_tree(watched)
    passed, failed = 0, []
    rows = []
    with open(os.path.join(HERE, 'catalogue.tsv')) as fh:
        for line in fh:
            line = line.rstrip('\n')
            if not line or line.startswith('#'):
                continue
            rows.append(line.split('\t'))
    names = set()
    for row in rows:
        name, code, words, kind, args = row[0], int(row[1]), row[2], row[3], row[4:]
        assert name not in names, name
        names.add(name)
        case = os.path.join(cases_dir, name)
        os.makedirs(case)
        if kind == 'scene-edit':
            find, repl = args[0].replace('\\n', '\n'), args[1].replace('\\n', '\n')
            assert find in base_scene, (name, find)
            with open(os.path.join(case, 'scene.yaml'), 'w') as fh:
                fh.write(base_scene.replace(find, repl, 1))
            argv = ['scene', 'validate', 'scene.yaml']
        elif kind == 'scene-text':
            with open(os.path.join(case, 'scene.yaml'), 'w') as fh:
                fh.write(args[0].replace('\\n', '\n'))
            argv = ['scene', 'validate', 'scene.yaml']
        elif kind == 'obs-edit':
            obs = copy.deepcopy(base_obs)
            set_path(obs, args[0], parse_value(args[1]))
            with open(os.path.join(case, 'obs.json'), 'w') as fh:
                dump(obs, fh)
            argv = ['calibrate', '--observations', 'obs.json', '--out', 'cal.json']
        elif kind in ('frame-edit', 'manifest-edit'):
            shutil.copytree(os.path.join(fx, 'ds'), os.path.join(case, 'ds'))
            if kind == 'frame-edit':
                t = copy.deepcopy(base_truth)
                set_path(t, args[0], parse_value(args[1]))
                with open(os.path.join(case, 'ds', first_truth), 'w') as fh:
                    dump(t, fh)
            else:
                m = copy.deepcopy(base_manifest)
                set_path(m, args[0], parse_value(args[1]))
                with open(os.path.join(case, 'ds', 'manifest.json'), 'w') as fh:
                    dump(m, fh)
            argv = ['detect', '--dataset', 'ds', '--out', 'obs.json']
        elif kind == 'cli':
            argv = [a.replace('{fx}', fx).replace('{case}', case).replace('{root}', ROOT) for a in args]
        else:
            raise SystemExit(f'{name}: unknown kind {kind}')
        outside_before = listing(work, case)
        inputs_before = sha_tree([case]) if kind != 'cli' else {}
        try:
            p = subprocess.run([sgcal] + argv, cwd=case, capture_output=True, text=True, timeout=120,
                               stdin=subprocess.DEVNULL)
            out, err, rc = p.stdout, p.stderr, p.returncode
        except subprocess.TimeoutExpired:
            out, err, rc = '', 'TIMEOUT', -1
        problems = []
        if rc != code:
            problems.append(f'exit {rc}, expected {code}')
        for w in words.split('|'):
            if w and w not in err:
                problems.append(f'message lacks {w!r}')
        if len(err) > 2000:
            problems.append(f'message of {len(err)} characters (a dumped value?)')
        if listing(work, case) != outside_before:
            problems.append('wrote outside its folder: ' + ', '.join(sorted(listing(work, case) ^ outside_before))[:200])
        inputs_after = sha_tree([case]) if kind != 'cli' else {}
        for p_, h in inputs_before.items():
            if inputs_after.get(p_) != h:
                problems.append(f'changed or removed its input {p_}')
        if problems:
            failed.append(f'{name}: ' + '; '.join(problems) + f'\n    stderr: {err.strip()[:300]}')
        else:
            passed += 1
    after = sha_tree(watched)
    if after != before:
        changed = sorted(k for k in set(before) | set(after) if before.get(k) != after.get(k))
        failed.append('inputs changed: ' + ', '.join(changed[:10]))
    for f in failed:
        print('FAIL ' + f)
    print(f'{passed} passed, {len(failed)} failed')
    return 1 if failed else 0


if __name__ == '__main__':
    sys.exit(main())
