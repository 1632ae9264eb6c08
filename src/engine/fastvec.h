/*
 * fastvec.h — optimized kernels for SUNDIALS serial vectors (private to the
 * engine).
 *
 * The distribution's SUNDIALS library is built without optimization, and for
 * a 6-state system its generic vector kernels (a loop with every local on
 * the stack, several calls per Runge-Kutta stage) cost far more than the
 * model itself. SUNDIALS lets a vector carry its own operation table; these
 * plain loops replace the hot entries of a serial vector's table. The data
 * layout is the serial one, so NV_DATA_S keeps working, and clones inherit
 * the table. Semantics follow the SUNDIALS vector documentation exactly.
 */
#ifndef CP_ENGINE_FASTVEC_H
#define CP_ENGINE_FASTVEC_H

#include <nvector/nvector_serial.h>

/* Install the kernels on serial vector v (before cloning it). */
void cp_fastvec_attach(N_Vector v);

#endif
