// A file that breaks the layer rule, for tests/check_layers.sh to catch.
#include "render/renderer.h"
