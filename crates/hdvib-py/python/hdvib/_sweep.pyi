import os
from typing import Any, Dict, List, Optional, Union

def sweep(
    spec: Union[str, "os.PathLike[str]"],
    out: Union[str, "os.PathLike[str]"],
    client: Optional[Any] = None,
    *,
    jobs: Optional[int] = None,
    shard: Optional[str] = None,
    resume: bool = False,
    force: bool = False,
    progress: bool = False,
) -> Union["pandas.DataFrame", List[Dict[str, Any]]]:  # noqa: F821
    """Runs a sweep spec into ``out`` (here, or on a Dask cluster with ``client``) and returns
    its index (the rows of ``cases.csv``)."""
