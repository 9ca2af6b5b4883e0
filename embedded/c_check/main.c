/* The exported C99 header in use from C: runs pendulum_policy_act on every observation
   of a float32 file and prints each action's bits ("a <k> <hex>") for
   pggpm_compare_actions, then an FNV-1a 64 checksum of them. Compiled with
   -std=c99 -Wall -Wextra -pedantic -Werror (embedded/CMakeLists.txt). */
#include <stdio.h>
#include <string.h>

#include "pendulum_policy.h"

int main(int argc, char **argv) {
  FILE *f;
  float observation[PENDULUM_POLICY_OBSERVATION_DIM];
  float action[PENDULUM_POLICY_ACTION_DIM];
  unsigned long k = 0;
  unsigned long long checksum = 14695981039346656037ull;
  if (argc != 2) {
    fprintf(stderr, "usage: c_policy_check <observations.f32>\n");
    return 2;
  }
  f = fopen(argv[1], "rb");
  if (!f) {
    fprintf(stderr, "c_policy_check: cannot open %s\n", argv[1]);
    return 1;
  }
  while (fread(observation, sizeof observation, 1, f) == 1) {
    int i;
    pendulum_policy_act(observation, action);
    for (i = 0; i < PENDULUM_POLICY_ACTION_DIM; ++i, ++k) {
      unsigned long bits;
      unsigned int b;
      unsigned int u32;
      memcpy(&u32, &action[i], sizeof u32);
      bits = u32;
      printf("a %lu %08lx\n", k, bits);
      for (b = 0; b < 4; ++b) {
        checksum ^= (bits >> (8 * b)) & 0xffu;
        checksum *= 1099511628211ull;
      }
    }
  }
  fclose(f);
  printf("checksum %016llx over %lu actions\n", checksum, k);
  return k > 0 ? 0 : 1;
}
