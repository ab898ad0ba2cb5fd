// The verbs of the singularis program. Each returns the process exit code; argv[1] is the verb.
#pragma once

namespace singularis::cli {

int runModelCommand(int argc, char** argv);
int runPlantCommand(int argc, char** argv);
int runSimCommand(int argc, char** argv);
int runValidateCommand(int argc, char** argv);
int runSecurityCommand(int argc, char** argv);
int runDeployCommand(int argc, char** argv);
int runSwitchCommand(int argc, char** argv);
int runRecordCommand(int argc, char** argv);
int runReplayCommand(int argc, char** argv);
int runAnalyzeCommand(int argc, char** argv);
int runDescribeCommand(int argc, char** argv);
int runTopicCommand(int argc, char** argv);
// The sub-verbs of singularis topic (argv[2] is the sub-verb).
int runTopicEcho(int argc, char** argv);
int runTopicHz(int argc, char** argv);
int runTopicInfo(int argc, char** argv);
int runTopicPub(int argc, char** argv);
// singularis param (argv[2] is the sub-verb: get).
int runParamCommand(int argc, char** argv);
// singularis list-controllers (options from argv[first_option]); also singularis switch --list.
int runListControllers(int argc, char** argv, int first_option);
int runBridgeCommand(int argc, char** argv);
int runInfoCommand(int argc, char** argv);
int runCompletionCommand(int argc, char** argv);

}  // namespace singularis::cli
