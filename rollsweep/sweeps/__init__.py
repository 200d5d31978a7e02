"""Many cases into one archive: the data model (:mod:`.cases`, :mod:`.kinds`), YAML specs (:mod:`.spec`),
warm-start chains and the worker's job (:mod:`.tasks`), executors, the journal and lock, the HDF5 archive,
the driver of ``rollsweep run`` (:mod:`.driver`), reports and merging."""
