# filled by the volume module
