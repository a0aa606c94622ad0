"""`wurster study --records DIR` (issue 16 item 3: a study longer than a working day goes on
from what a fresh clone holds): the tests' tiny study (tests/studies/tiny.yaml).

1. A study with --records writes, for each run that finished and was analysed, a whole
   record DIR/<run>/ (definition, attempts, done marker, summary.csv, simulated time) and
   nothing else there (no temporary folder left);
2. a fresh output folder with the same records (a fresh clone on another machine) runs
   nothing and makes no bed: both runs are reported from their records, with the same
   table cells as the study that ran them, and the summary says so;
3. a record whose definition differs from the run's in a key that changes what is computed
   (here the end time) is not used: the study says which key, makes that run (and its bed)
   and replaces the record with the new run's; the other run stays recorded;
4. a record missing a file (half copied by hand) or whose definition this build cannot read
   is not used either, and is made whole again by the run."""
import csv
import os
import subprocess

import harness as h

wurster = h.exe("wurster")
tiny = os.path.join(h.SOURCE, "tests", "studies", "tiny.yaml")
box = h.test_config("restart-bed.yaml")
base = h.tmpdir("study-records")
records = os.path.join(base, "records")


def study(path, out, *extra):
    p = subprocess.run([wurster, "study", path, "--output", out, "--records", records,
                        "--no-plots", "--progress-interval", "2"] + list(extra),
                       capture_output=True, text=True, timeout=300)
    print(f"rc={p.returncode}\n{p.stdout[-1500:]}{p.stderr[-3000:]}")
    return p


def rows_of(out):
    with open(os.path.join(out, "comparison.csv")) as f:
        return {r["run"]: r for r in csv.DictReader(f)}


def read(path):
    with open(path) as f:
        return f.read()


# 1. The study that runs writes the records.
first = os.path.join(base, "first")
p = study(tiny, first)
h.check(p.returncode == 0, "the study with --records exited 0")
h.check(sorted(os.listdir(records)) == ["gidaspow", "wen-yu"],
        f"one record per finished run, nothing else ({sorted(os.listdir(records))})")
for run in ("gidaspow", "wen-yu"):
    rec = os.path.join(records, run)
    files = sorted(os.listdir(rec))
    for f in ("attempts", "definition.yaml", "done", "simulated_s", "summary.csv"):
        h.check(f in files, f"{run}: the record has {f} ({files})")
    h.check(read(os.path.join(rec, "definition.yaml")) == read(os.path.join(first, "runs", run + ".yaml")),
            f"{run}: the record's definition is the run's")
    h.check(read(os.path.join(rec, "summary.csv")) ==
            read(os.path.join(first, "analysis", run, "summary.csv")),
            f"{run}: the record's summary is the run's analysis")
    h.check(abs(float(read(os.path.join(rec, "simulated_s"))) - 0.02) < 1e-9,
            f"{run}: the record holds the simulated time reached")
ran = rows_of(first)

# 2. A fresh folder (another machine, a fresh clone) with the records: nothing runs.
fresh = os.path.join(base, "fresh")
p = study(tiny, fresh)
h.check(p.returncode == 0, "the study on a fresh folder with the records exited 0")
h.check("started" not in p.stderr, "nothing was started: no bed, no run")
h.check(p.stderr.count("(finished with the same definition), skipped") == 2,
        "both runs are said to be recorded and skipped")
h.check(os.listdir(os.path.join(fresh, "beds")) == [], "no bed was made")
got = rows_of(fresh)
for run in ("gidaspow", "wen-yu"):
    differs = [k for k in ran[run] if ran[run][k] != got[run][k]]
    h.check(differs == [], f"{run}: the recorded row equals the row of the study that ran it "
                           f"(differs in {differs})")
    h.check(got[run]["status"] == "done" and got[run]["wall_s"] != "" and got[run]["revision"] != "",
            f"{run}: done, with the wall time and revision of the machine that ran it")
h.check(read(os.path.join(fresh, "README.md")).count("done (from its record)") == 2,
        "the summary says both rows come from records")

p = study(tiny, os.path.join(base, "checked"), "--check")
h.check(p.returncode == 0 and p.stdout.count(", not run again") == 2,
        "--check lists both runs as recorded, not to be run again")

# 3. A record of another definition (a longer end time) is not used: the run is made.
longer = os.path.join(h.tmpdir("study-records-longer"), "tiny.yaml")
with open(longer, "w") as f:
    f.write(read(tiny).replace("../integration/configs/restart-bed.yaml", box)
            .replace("    set: {coupling.drag.model: wen_yu}",
                     "    set: {coupling.drag.model: wen_yu}\n    end_time: 0.03"))
third = os.path.join(base, "third")
p = study(longer, third)
h.check(p.returncode == 0, "the study with one changed run exited 0")
h.check("wen-yu: its record" in p.stderr and "is not used" in p.stderr and "run.end_time" in p.stderr,
        "the study says why wen-yu's record is not used, naming the key")
h.check("started wen-yu" in p.stderr and "started gidaspow" not in p.stderr,
        "wen-yu ran, gidaspow stayed recorded")
h.check(abs(float(read(os.path.join(records, "wen-yu", "simulated_s"))) - 0.03) < 1e-9 and
        "end_time: 0.03" in read(os.path.join(records, "wen-yu", "definition.yaml")),
        "wen-yu's record was replaced by the new run's (0.03 s)")
h.check(sorted(os.listdir(records)) == ["gidaspow", "wen-yu"], "no temporary folder left in the records")

# 4. A half record, and a record this build cannot read, are not used; the runs make them whole.
os.remove(os.path.join(records, "gidaspow", "summary.csv"))
definition = os.path.join(records, "wen-yu", "definition.yaml")
with open(definition, "a") as f:
    f.write("no_such_section:\n  key: 1\n")
fourth = os.path.join(base, "fourth")
p = study(longer, fourth)
h.check(p.returncode == 0, "the study over a half record and an unreadable one exited 0")
h.check("started gidaspow" in p.stderr and "started wen-yu" in p.stderr, "both runs were made again")
h.check("cannot read its definition" in p.stderr and "definition.yaml:" in p.stderr and
        "no_such_section" in p.stderr, "the unreadable definition is named, with its file and key")
h.check("gidaspow: its record" in p.stderr and "it has no summary.csv" in p.stderr,
        "the half record is said to lack its summary.csv")
h.check(os.path.exists(os.path.join(records, "gidaspow", "summary.csv")) and
        "no_such_section" not in read(definition), "both records were written whole again")
