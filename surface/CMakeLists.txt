# filled by the surface module
