// Where a deployment's relative paths and a deployment named on the command line are found.
//
// A deployment names its profiles, scenario, robot and plugins relative to its own directory
// (deploy/wrist-crossing.xml: profiles/singularis-qos.xml). A copy of a shipped deployment made
// elsewhere (cp share/singularis/deploy/wrist-crossing.xml ~/my.xml, then edited) keeps working:
// a relative path that does not exist beside the file is taken from the installation's deploy
// directory (<prefix>/share/singularis/deploy, found beside the framework library; in a build
// tree, the source tree's deploy/), if it exists there. A path that exists beside the file always
// wins; an absolute path is used as it is.
#pragma once

#include <string>
#include <vector>

namespace singularis::framework {

// <prefix>/share/singularis/deploy (or $SINGULARIS_DATA_DIR/deploy); "" when there is none.
std::string installedDeployDirectory();
// <prefix>/share/singularis as the programs and the shipped plugin find it beside their lib/ (not
// resolved through links; $SINGULARIS_DATA_DIR when set); "" when it has no deploy/.
std::string installedDataDirectory();

// `path` as a deployment in `base_dir` names it (see the header comment).
std::string resolveDataPath(const std::string& base_dir, const std::string& path);

// The shipped deployments: the names of installedDeployDirectory()'s *.xml files, sorted.
std::vector<std::string> shippedDeployments();

// A deployment named on the command line: a path to a file (as given), or NAME, a shipped
// deployment (installedDeployDirectory()/NAME.xml). Throws std::invalid_argument with one line:
// "no deployment 'NAME': no such file, and no shipped deployment of that name (shipped: ...)".
std::string findDeployment(const std::string& file_or_name);

}  // namespace singularis::framework
