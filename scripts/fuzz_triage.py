#!/usr/bin/env python3
"""Says whether a libFuzzer failure happened inside HDF5 or elsewhere (scripts/fuzz.sh).

    fuzz_triage.py LOG

reads the output of a libFuzzer run that stopped on a failure and prints one line,
"hdf5 SUMMARY" or "other SUMMARY", then exits 0.

A failure is "hdf5" when every stack that matters starts, below the sanitizer and libFuzzer
runtimes and libc's memory functions, in the HDF5 library: the crash or hang site, the allocation
and free sites of the memory a heap error touched, and the allocation site of every leaked
object; or when glibc's stack protector fired (only uninstrumented code has stack canaries). HDF5 1.10 (Debian 12) crashes, hangs, leaks and makes huge allocations on many damaged
files inside its own code; hjzones cannot fix that (docs/fuzzing.md). Anything else is "other":
an UndefinedBehaviorSanitizer report (only hjzones and the headers it includes are instrumented),
a broken postcondition of the fuzz target, a crash in hjzones code, a heap error on memory that
hjzones allocated, a leak of memory that hjzones allocated, or a report this script does not
understand.

Limitation: a leak of memory that HDF5 allocated for hjzones (e.g. variable-length strings that
the caller must reclaim) counts as "hdf5".
"""
import re
import sys

FRAME = re.compile(r"^\s*#\d+ 0x[0-9a-f]+(?: in (?P<func>.+?))?(?: (?P<loc>\S+:\d+(?::\d+)?))?"
                   r"(?:\s+\((?P<module>[^+()]+)\+0x[0-9a-f]+\))?(?: \(BuildId: [0-9a-f]+\))?\s*$")
# Frames of the sanitizer and libFuzzer runtimes and of libc's signal and memory functions.
RUNTIME_FUNCS = re.compile(
    r"^(__interceptor_|__asan|__lsan|__ubsan|__sanitizer|__interception|fuzzer::|malloc$|calloc$|"
    r"realloc$|free$|operator new|operator delete|__mem(cpy|move|set|cmp)|__strn?(len|cmp|cpy)|"
    r"raise$|abort$|__pthread_kill|__assert|__libc_|_start$|MallocHook|"
    r"__mmap|__munmap|internal_)")
RUNTIME_MODULES = re.compile(r"/(libc\.so|libc-|ld-linux|libclang_rt)")
REPORT = re.compile(
    r"(ERROR: AddressSanitizer: .*|ERROR: LeakSanitizer: detected memory leaks|"
    r"ERROR: libFuzzer: .*|runtime error: .*|postcondition violated: .*|"
    r"HDF5 object\(s\) left open.*|parsed scenario fails validate.*|header's axes are invalid.*|"
    r"cannot write .*)")


def stacks(lines):
    """The stacks of the report, each as (heading, frames)."""
    out, heading, frames = [], "", None
    for line in lines:
        m = FRAME.match(line)
        if m:
            if frames is None:
                frames = []
                out.append((heading, frames))
            frames.append(m)
        else:
            frames = None
            if line.strip():
                heading = line.strip()
    return out


def first_own_frame(frames):
    for m in frames:
        func, module = m.group("func") or "", m.group("module") or ""
        if RUNTIME_MODULES.search(module) and not func.startswith("hjzones"):
            continue
        if RUNTIME_FUNCS.match(func):
            continue
        return m
    return None


def in_hdf5(m):
    return m is not None and "libhdf5" in (m.group("module") or "")


def describe(m):
    if m is None:
        return "?"
    func = (m.group("func") or "").split("(")[0] or "?"
    where = m.group("loc") or m.group("module") or ""
    return f"{func} {where.split('/')[-1]}".strip()


def main():
    text = open(sys.argv[1], errors="replace").read()
    lines = text.splitlines()
    # glibc's stack protector: only uninstrumented code has canaries (clang adds none here, and
    # ASan reports stack overflows in hjzones' code itself), and of that code only HDF5 decodes
    # the input. The stack is then too damaged for a report.
    if "*** stack smashing detected ***" in text:
        print("hdf5: stack smashing detected (a stack canary in uninstrumented code)")
        return
    start = next((i for i, line in enumerate(lines) if REPORT.search(line)), None)
    if start is None:
        print("other: no sanitizer or libFuzzer report found")
        return
    kind = REPORT.search(lines[start]).group(1)
    if kind.startswith("ERROR: AddressSanitizer"):  # the kind of error, without its addresses
        kind = re.split(r" on | at | \(|: (?=memory)", kind)[0]
    if not kind.startswith(("ERROR: AddressSanitizer", "ERROR: LeakSanitizer", "ERROR: libFuzzer")):
        print(f"other: {kind}")
        return
    # The report's stacks up to libFuzzer's "MS:" (mutation) or SUMMARY line.
    end = next((i for i in range(start, len(lines))
                if lines[i].startswith(("SUMMARY:", "MS: "))), len(lines))
    report = stacks(lines[start:end])
    if kind.startswith("ERROR: LeakSanitizer"):
        relevant = [f for heading, f in report if "leak of" in heading]
    elif "timeout" in kind or "out-of-memory" in kind or "deadly signal" in kind:
        relevant = [f for _, f in report[:1]]
    else:  # the access or fault site, and where the memory was allocated or freed
        relevant = [f for _, f in report[:1]] + [f for heading, f in report
                                 if "allocated by" in heading or "freed by" in heading]
    sites = [first_own_frame(f) for f in relevant]
    verdict = "hdf5" if sites and all(in_hdf5(m) for m in sites) else "other"
    print(f"{verdict}: {kind.replace('ERROR: ', '')} in {describe(sites[0] if sites else None)}")


if __name__ == "__main__":
    main()
