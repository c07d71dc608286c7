#pragma once

// A job's status as status.json and report.json's tiles hold it: the keys of JobStatus::Fields.

#include <nlohmann/json.hpp>
#include <string>

#include "satstereo/pipeline/job_status.h"

namespace satstereo {

// status.json: the status, and what it is the result of.
struct JobStatusFile {
  JobStatus status;
  std::string key;     // RunPlan::JobKey: a job of other inputs or options is not reused
  std::string plan;    // RunPlan::JobsKey of the plan that ran it
  std::string inputs;  // its views' fingerprints
  std::string name;    // the job's

  template <typename Self, typename Visit>
  static void Fields(Self& o, Visit&& visit) {
    JobStatus::Fields(o.status, visit);
    visit(Field{"key", "", 0, 0, "what the result depends on (RunPlan::JobKey)"}, o.key);
    visit(Field{"plan", "", 0, 0, "the jobs' key of the plan that ran it"}, o.plan);
    visit(Field{"inputs", "", 0, 0, "its views' fingerprints"}, o.inputs);
    visit(Field{"name", "", 0, 0, "the job's name"}, o.name);
  }
};

nlohmann::json JobStatusToJson(const JobStatus& status);
// Throws Error(kInvalidInput) naming `source` and the key for a missing, unknown or mistyped key.
JobStatusFile JobStatusFileFromJson(const nlohmann::json& json, const std::string& source);

}  // namespace satstereo
