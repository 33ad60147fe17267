#pragma once
// Every public header of the anchoring library (all its parts). Including a
// part's own headers builds faster; this one is for a first program.

#include "anchoring/version.hpp"

// core (anchoring::core)
#include "anchoring/anchor.hpp"
#include "anchoring/anchoring_model.hpp"
#include "anchoring/anchoring_system.hpp"
#include "anchoring/assignment.hpp"
#include "anchoring/camera.hpp"
#include "anchoring/data_association.hpp"
#include "anchoring/planar_grid.hpp"
#include "anchoring/recording.hpp"
#include "anchoring/recording_source.hpp"
#include "anchoring/removed_object_detector.hpp"
#include "anchoring/run_driver.hpp"
#include "anchoring/scene_features.hpp"
#include "anchoring/scene_graph.hpp"
#include "anchoring/scene_graph_boost.hpp"
#include "anchoring/similarity.hpp"
#include "anchoring/world_model.hpp"

// recording (anchoring::recording)
#include "anchoring/point_cloud_io.hpp"
#include "anchoring/recording_reader.hpp"
#include "anchoring/recording_statistics.hpp"
#include "anchoring/recording_writer.hpp"

// blackboard (anchoring::blackboard)
#include "anchoring/blackboard.hpp"
#include "anchoring/blackboard_observer.hpp"
#include "anchoring/blackboard_store.hpp"
#include "anchoring/fluent.hpp"
#include "anchoring/fluent_listing.hpp"

// simulation (anchoring::simulation)
#include "anchoring/simulator.hpp"

// evaluation (anchoring::evaluation)
#include "anchoring/evaluation.hpp"
#include "anchoring/evaluation_report.hpp"
#include "anchoring/track_evaluation.hpp"
#include "anchoring/training.hpp"

// visual (anchoring::visual)
#include "anchoring/evaluation_figures.hpp"
#include "anchoring/png_file.hpp"
#include "anchoring/replay.hpp"
