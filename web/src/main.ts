/** Entry: `/` shows the project list, `/p/{id}` a project's workspace. The workspace
 * (three.js, Yjs) loads as its own chunk, so the project list stays small. */
import "./ui/style.css";
import { showProjectList } from "./ui/projects";

const root = document.getElementById("app") as HTMLElement;
const match = /^\/p\/([A-Za-z0-9_-]{1,64})\/?$/.exec(location.pathname);
if (match) {
  const projectId = match[1];
  import("./workspace")
    .then(({ openWorkspace }) => openWorkspace(root, projectId))
    .catch((err: Error) => {
      root.textContent = `The workspace could not start: ${err.message}`;
    });
} else {
  showProjectList(root);
}
