"""The paper's figures from sweep archives and theory (:mod:`.figures`); reads, never writes, an archive."""
