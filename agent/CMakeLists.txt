# Library target of this folder: added by its issue (see README.md).
