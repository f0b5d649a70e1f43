# Conda environment for snakelab: the same package set as `pip install -e ".[dev]"`
# (dev includes the nest and gym extras: NEST and Gymnasium, and Playwright for the browser
# test, which drives the system Chromium: Debian's chromium package, or set SNAKELAB_CHROMIUM).
# Create with:  conda env create -f environment.yml && conda activate snakelab
name: snakelab
channels:
  - conda-forge
dependencies:
  - python>=3.11
  - pip
  - pip:
      - -e ".[dev]"
