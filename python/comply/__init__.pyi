from ._comply import BadInput as BadInput
from ._comply import Error as Error
from ._comply import Hit as Hit
from ._comply import Map as Map
from ._comply import Task as Task
from ._comply import __version__ as __version__

class ComplyWarning(UserWarning): ...
