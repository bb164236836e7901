/** Stylesheets of the animation panels (injected once; plain CSS, no framework). */

export const TIMELINE_CSS = `
.kg-timeline { display: flex; flex-direction: column; gap: 4px; font: 12px system-ui, sans-serif; min-height: 140px; }
.kg-tl-toolbar { display: flex; flex-wrap: wrap; gap: 4px; align-items: center; }
.kg-tl-toolbar input[type=number] { width: 4.5em; }
.kg-tl-status { margin-left: auto; color: #555; font-variant-numeric: tabular-nums; }
.kg-tl-lanes { position: relative; padding-left: 140px; user-select: none; touch-action: none; }
.kg-tl-inner { position: relative; }
.kg-tl-ruler { position: relative; height: 18px; border-bottom: 1px solid #bbb; cursor: col-resize; }
.kg-tl-tick { position: absolute; top: 0; font-size: 10px; color: #666; white-space: nowrap; border-left: 1px solid #bbb; padding-left: 2px; }
.kg-tl-rows { position: relative; min-height: 40px; }
.kg-tl-row { position: relative; height: 20px; border-bottom: 1px solid #eee; }
.kg-tl-label { position: absolute; left: -140px; width: 136px; overflow: hidden; text-overflow: ellipsis; white-space: nowrap; line-height: 20px; }
.kg-tl-lane { position: absolute; inset: 0; }
.kg-tl-key { position: absolute; top: 4px; width: 11px; height: 11px; margin-left: -6px; padding: 0; border: 1px solid #333;
  background: #f4c542; transform-origin: center; rotate: 45deg; cursor: ew-resize; z-index: 1; }
.kg-tl-key.kg-step { background: #9aa; } .kg-tl-key.kg-bezier { background: #7cc36e; } .kg-tl-key.kg-tcb { background: #c38ee0; }
.kg-tl-key[aria-pressed=true] { outline: 2px solid #1f6feb; background: #fff; }
.kg-tl-block { position: absolute; top: 3px; height: 14px; background: #cfe3ff; border: 1px solid #5b8bd6; font-size: 10px; text-align: center; overflow: hidden; }
.kg-tl-bars { height: 26px; }
.kg-tl-bar { position: absolute; height: 5px; opacity: 0.8; }
.kg-tl-bar.kg-critical { height: 6px; outline: 1px solid #000; }
.kg-tl-playhead { position: absolute; top: 0; bottom: 0; width: 2px; margin-left: -1px; background: #e5484d; pointer-events: none; }
.kg-tl-playhead:focus { outline: 2px solid #1f6feb; }
.kg-tl-range { position: absolute; top: 0; height: 18px; background: rgba(31, 111, 235, 0.12); pointer-events: none; }
.kg-tl-box { position: absolute; border: 1px dashed #1f6feb; background: rgba(31, 111, 235, 0.08); pointer-events: none; }
.kg-curves svg, .kg-story svg { width: 100%; background: #fbfbfb; border: 1px solid #ddd; touch-action: none; }
.kg-panel-row { display: flex; flex-wrap: wrap; gap: 4px; align-items: center; margin: 3px 0; }
.kg-field { display: inline-flex; gap: 3px; align-items: center; }
.kg-field input[type=number] { width: 5em; }
.kg-error { color: #b00020; }
`;
