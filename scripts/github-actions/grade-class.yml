# Grade a whole class on a matrix of GitHub Actions runners: job K of N grades the K-th of N
# stable slices (`grade-class --shard K/N`), then one job merges them into grades.csv.
#
# Copy this file to .github/workflows/ of the instructor's private repository (a checkout of
# this course, with the class's SUBMISSIONS/<student>/<notebooks> in it) and run it from the
# Actions tab. More runners: add numbers to `shard`; N follows from the matrix.
name: Grade the class
on:
  workflow_dispatch:
    inputs:
      submissions:
        description: "the folder of SUBMISSIONS/<student>/ in this repository"
        default: submissions
permissions:
  contents: read
jobs:
  grade:
    runs-on: ubuntu-latest
    timeout-minutes: 360
    strategy:
      fail-fast: false
      matrix:
        shard: [1, 2, 3, 4]
    steps:
      - uses: actions/checkout@v4
      - uses: actions/setup-python@v5
        with:
          python-version: "3.11"
      - name: Install bubblewrap, which sandboxes each submission
        run: |
          sudo apt-get update -qq && sudo apt-get install -y -qq bubblewrap
          # Ubuntu 24.04 keeps unprivileged user namespaces, which bubblewrap needs, behind AppArmor.
          sudo sysctl -w kernel.apparmor_restrict_unprivileged_userns=0 || true
      - name: Install the course (torch from PyTorch's CPU-only index)
        run: |
          python -m pip install --index-url https://download.pytorch.org/whl/cpu torch==2.13.0
          python -m pip install -c constraints.txt -e .
      - name: Grade shard ${{ matrix.shard }} of ${{ strategy.job-total }}
        env:
          SUBMISSIONS: ${{ inputs.submissions }}
          K: ${{ matrix.shard }}
          N: ${{ strategy.job-total }}
        run: autograder grade-class "$SUBMISSIONS" --out "results/shard-$K" --jobs 2 --shard "$K/$N"
      - uses: actions/upload-artifact@v4
        with:
          name: results-shard-${{ matrix.shard }}
          path: results/shard-${{ matrix.shard }}
  merge:
    needs: grade
    runs-on: ubuntu-latest
    steps:
      - uses: actions/checkout@v4
      - uses: actions/setup-python@v5
        with:
          python-version: "3.11"
      - name: Install the course (torch from PyTorch's CPU-only index)
        run: |
          python -m pip install --index-url https://download.pytorch.org/whl/cpu torch==2.13.0
          python -m pip install -c constraints.txt -e .
      - uses: actions/download-artifact@v4
        with:
          pattern: results-shard-*
          path: shards
      - name: Merge the shards into grades.csv
        run: autograder merge shards/results-shard-* --out results
      - uses: actions/upload-artifact@v4
        with:
          name: grades
          path: results/grades.csv
