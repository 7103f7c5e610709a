#include <gtest/gtest.h>
#include "outlets/cap.h"
TEST(Cap, Placeholder) {}
