// Fixture for structure.detects_backward_include (safety may include loop).
#pragma once
