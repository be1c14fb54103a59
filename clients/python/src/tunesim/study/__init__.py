"""Studies: Optuna searches over designer parameters whose trials run on Dask distributed
(tunesim-study). spec reads the study file, space and objectives check it against the parameter
table and the manoeuvres' metrics, trial is what a worker runs, execute talks to Dask, driver
drives Optuna, outputs / plots / report write the results, progress the terminal line."""

from .errors import StudyError
from .spec import Study, load

__all__ = ["Study", "StudyError", "load"]
