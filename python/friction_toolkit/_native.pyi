# The extension module (Rust, PyO3). Use the typed public modules instead:
# friction_toolkit.models, .identify, .observers, .control, .experiments.
from types import ModuleType

__version__: str
models: ModuleType
identify: ModuleType
observers: ModuleType
control: ModuleType
experiments: ModuleType
