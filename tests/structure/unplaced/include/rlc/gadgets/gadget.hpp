// Fixture for structure.detects_unplaced_folder: a folder without a room.
#pragma once
