"""docker/apt-mirror.sh: the container's Debian mirror comes from the host's apt sources
(one-line and deb822 formats), never from a host name in the repository; without a Debian
source it fails and says to set WURSTER_DEBIAN_MIRROR."""
import os
import subprocess

import harness as h

script = os.path.join(h.SOURCE, "docker", "apt-mirror.sh")


def mirror(files):
    etc = h.tmpdir("apt")
    os.makedirs(os.path.join(etc, "sources.list.d"))
    for name, text in files.items():
        with open(os.path.join(etc, name), "w") as f:
            f.write(text)
    p = subprocess.run(["bash", script, etc], capture_output=True, text=True, timeout=30)
    return p.returncode, p.stdout.split(), p.stderr


# One-line format with options, a comment and a source of another type.
rc, out, _ = mirror({"sources.list": "# deb http://commented.invalid/debian bookworm main\n"
                                     "deb-src http://src.invalid/debian bookworm main\n"
                                     "deb [arch=amd64 signed-by=/k.gpg] http://one.invalid/debian/ "
                                     "bookworm main\n"
                                     "deb http://one.invalid/debian-security bookworm-security main\n"})
h.check(rc == 0 and out == ["http://one.invalid/debian", "http://one.invalid/debian-security"],
        f"one-line sources.list gives its main and security archives ({out})")

# deb822: a disabled stanza is skipped; security derived when not listed.
rc, out, _ = mirror({"sources.list.d/a.sources": "Types: deb\nURIs: http://off.invalid/debian\n"
                                                 "Suites: bookworm\nEnabled: no\n\n"
                                                 "Types: deb\n# a comment\n"
                                                 "URIs: http://two.invalid/mirror/debian\n"
                                                 "Suites: bookworm bookworm-updates\n"
                                                 "Components: main\n"})
h.check(rc == 0 and out == ["http://two.invalid/mirror/debian",
                            "http://two.invalid/mirror/debian-security"],
        f"deb822 .sources: the enabled stanza, security beside it ({out})")

rc, out, err = mirror({})
h.check(rc != 0 and out == [] and "WURSTER_DEBIAN_MIRROR" in err,
        "no source: an error that names WURSTER_DEBIAN_MIRROR")

with open(os.path.join(h.SOURCE, "docker", "run-tests.sh")) as f:
    text = f.read()
h.check("apt-mirror.sh" in text and "://" not in text,
        "run-tests.sh takes its default mirror from apt-mirror.sh and names no host itself")
