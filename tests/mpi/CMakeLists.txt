# MPI tests (label mpi): added with the cluster mode.
