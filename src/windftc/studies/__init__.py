"""One study per chapter (registered as ``windftc.studies`` entry points, see :mod:`windftc.study`)."""
