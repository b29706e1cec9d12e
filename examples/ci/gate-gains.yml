# A GitHub Actions job that gates a gain change on the packaged FMU: it bundles the FMUs,
# simulates the committed config headlessly and fails the check, with a one-line reason,
# when the run breaks a torque or velocity limit, does not settle, or settles after 12 s.
# Copy it to .github/workflows/ to use it. tuner/tests/simulate.rs runs the gate's command.
name: gate-gains

on:
  pull_request:
    paths:
      - "examples/ci/gains.toml"
      - "src/**"
      - "tuner/**"
  push:
    branches: [main]

jobs:
  gate:
    runs-on: ubuntu-latest
    steps:
      - uses: actions/checkout@v4
      - uses: dtolnay/rust-toolchain@stable
      - name: Package the FMUs
        run: cargo xtask bundle
      - name: Build the tuner
        run: cargo build --release --locked -p wmr-tuner
      - name: Gate on the committed gains
        run: target/release/wmr-tuner --fmu target/fmu/WmrTracking.fmu simulate --config examples/ci/gains.toml --require limits,settled --max-settling-time 12 --out gate-run.csv
      - name: Keep the run's time series
        if: always()
        uses: actions/upload-artifact@v4
        with:
          name: gate-run
          path: gate-run.csv
