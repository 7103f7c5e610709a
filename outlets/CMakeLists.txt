# filled by the outlets module
