"""The machine and the build a figure was taken on, for every table's header."""
import os
import platform
import subprocess


def cpu_name():
    """The CPU's model name from /proc/cpuinfo (platform.processor() elsewhere)."""
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor()


def cpu_family():
    """'family F model M' from /proc/cpuinfo ('' when unknown): a VM's model name can be as bare
    as 'AMD EPYC', and the family tells Zen 2 (23) from Zen 3 (25)."""
    info = {}
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                key, _, value = line.partition(":")
                if key.strip() in ("cpu family", "model"):
                    info.setdefault(key.strip(), value.strip())
    except OSError:
        pass
    if "cpu family" in info and "model" in info:
        return "family %s model %s" % (info["cpu family"], info["model"])
    return ""


def cpu_model():
    """The model name with its family: 'AMD EPYC (family 25 model 1)'."""
    family = cpu_family()
    return cpu_name() + (" (%s)" % family if family else "")


def cpu_isa():
    """The widest vector ISA the kernel reports: avx512f, avx2, sse4_2 or ''."""
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("flags"):
                    flags = set(line.split(":", 1)[1].split())
                    for isa in ("avx512f", "avx2", "sse4_2"):
                        if isa in flags:
                            return isa + ("+fma" if "fma" in flags else "")
    except OSError:
        pass
    return ""


def git_commit():
    """The short commit of the tree the scripts run from ('unknown' outside git)."""
    try:
        return subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True,
                              text=True, cwd=os.path.dirname(os.path.abspath(__file__)),
                              check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"
