import sys
from pathlib import Path

# Put tests/ on sys.path so test modules anywhere can `from references.analytic import ...` under
# --import-mode=importlib.
sys.path.insert(0, str(Path(__file__).parent))
