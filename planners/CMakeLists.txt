# Path ordering, grid paths and the OMPL repair of colliding segments land here (see README.md).
# Nothing is built yet: the foundation issue only lays out the folder.
