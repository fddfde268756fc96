// Operand access of the plain GEMMs: A and B already in the packed texel layout (see
// linalg_gemm.glsl); the includer defines FETCH_A(texel) and FETCH_B(texel).
#define A_SETUP()                                               \
  int a_row[TM];                                                \
  [[unroll]] for (int i = 0; i < TM; ++i)                       \
    a_row[i] = p.offA4 + batch * p.strideA4 + min(m0 + i, p.M - 1) * p.lda4;
#define LOAD_A(i, k4) FETCH_A(a_row[i] + (k4))
#define B_SETUP()                                               \
  int b_col[TN4];                                               \
  [[unroll]] for (int j = 0; j < TN4; ++j)                      \
    b_col[j] = p.offB4 + batch * p.strideB4 + min(col_base + lanes * j, p.N4 - 1);
#define B_ROW(k) const int brow = (k) * p.ldb4;
#define LOAD_B(j) FETCH_B(brow + b_col[j])
