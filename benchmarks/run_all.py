"""Runs every benchmark: the Google Benchmark binaries of the C++ build (medians of 5 repetitions)
and the Python comparison scripts. Usage: run_all.py [BUILD_DIR] (default build/cpp)."""
import json
import pathlib
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parents[1]


def run_binary(path):
    out = subprocess.run([str(path), "--benchmark_repetitions=5", "--benchmark_report_aggregates_only=true",
                          "--benchmark_format=json"], check=True, capture_output=True, text=True).stdout
    print(f"\n## {path.name} (median CPU time)\n")
    for bench in json.loads(out)["benchmarks"]:
        if bench.get("aggregate_name") == "median":
            label = f" {bench['label']}" if bench.get("label") else ""
            print(f"{bench['run_name']:55s} {bench['cpu_time']:12.1f} {bench['time_unit']}{label}")


def main():
    build = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ROOT / "build" / "cpp")
    binaries = sorted((build / "benchmarks").glob("bench_*"))
    if not binaries:
        sys.exit(f"no benchmark binaries in {build / 'benchmarks'}: build with -DPSOFNN_BUILD_BENCHMARKS=ON")
    for binary in binaries:
        if binary.is_file() and binary.stat().st_mode & 0o111:
            run_binary(binary)
    for script in sorted((ROOT / "benchmarks").glob("bench_*.py")):
        print(f"\n## {script.name}\n", flush=True)
        subprocess.run([sys.executable, str(script)], check=True)


if __name__ == "__main__":
    main()
