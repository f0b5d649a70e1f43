# Conda environment for snakelab: the same package set as `pip install -e ".[dev]"`
# (dev includes the nest, gym and cluster extras: NEST, Gymnasium and Dask; and Playwright for
# the browser test, which drives the system Chromium: Debian's chromium package, or set
# SNAKELAB_CHROMIUM; joblib is listed here too so that conda, not pip, provides it).
# Create with:  conda env create -f environment.yml && conda activate snakelab
name: snakelab
channels:
  - conda-forge
dependencies:
  - python>=3.11
  - pip
  - joblib>=1.3
  - pip:
      - -e ".[dev]"
