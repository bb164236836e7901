/** Entry: `/` shows the project list, `/p/{id}` a project's workspace. */
import "./ui/style.css";
import { showProjectList } from "./ui/projects";
import { openWorkspace } from "./workspace";

const root = document.getElementById("app") as HTMLElement;
const match = /^\/p\/([A-Za-z0-9_-]{1,64})\/?$/.exec(location.pathname);
if (match) {
  openWorkspace(root, match[1]);
} else {
  showProjectList(root);
}
