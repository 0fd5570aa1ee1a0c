//! The page's start: the renderer asked for (`?renderer=`, else WebGPU, falling back to
//! WebGL2), eframe started on the canvas `threedflow_canvas`, and the loading note
//! replaced by the page or by why it could not start.

use super::*;

/// "webgl", or "webgl, drawn on the CPU (no GPU in use)" for a software adapter.
pub(super) fn renderer_label(name: &str, software: bool) -> String {
    if software {
        format!("{name}, drawn on the CPU (no GPU in use)")
    } else {
        name.to_string()
    }
}

/// Starts the page on the canvas `threedflow_canvas`.
pub fn start() {
    console_error_panic_hook::set_once();
    let forced = param("renderer");
    let backends = match forced.as_deref() {
        Some("webgl") => wgpu::Backends::GL,
        Some("webgpu") => wgpu::Backends::BROWSER_WEBGPU,
        _ => wgpu::Backends::BROWSER_WEBGPU | wgpu::Backends::GL,
    };
    let mut options = eframe::WebOptions {
        depth_buffer: 24,
        ..Default::default()
    };
    if let egui_wgpu::WgpuSetup::CreateNew(c) = &mut options.wgpu_options.wgpu_setup {
        c.instance_descriptor.backends = backends;
    }
    options.should_prevent_default = Box::new(|ev| match ev {
        egui::Event::MouseWheel { .. } | egui::Event::Zoom(_) => ENGAGED.load(Ordering::Relaxed),
        _ => true,
    });
    wasm_bindgen_futures::spawn_local(async move {
        let doc = window().document().expect("a document");
        let canvas: web_sys::HtmlCanvasElement = match doc.get_element_by_id("threedflow_canvas") {
            Some(c) => c.unchecked_into(),
            None => return,
        };
        let renderer = Rc::new(RefCell::new(String::new()));
        let r2 = renderer.clone();
        let result = eframe::WebRunner::new()
            .start(
                canvas,
                options,
                Box::new(move |cc| {
                    let info = cc
                        .wgpu_render_state
                        .as_ref()
                        .map(|rs| rs.adapter.get_info());
                    let name = match info.as_ref().map(|i| i.backend) {
                        Some(wgpu::Backend::BrowserWebGpu) => "webgpu",
                        Some(wgpu::Backend::Gl) => "webgl",
                        Some(_) => "other",
                        None => "none",
                    }
                    .to_string();
                    let software = info.is_some_and(|i| i.device_type == wgpu::DeviceType::Cpu);
                    *r2.borrow_mut() = renderer_label(&name, software);
                    Ok(Box::new(ThreeFlowApp::new(cc, name, software)))
                }),
            )
            .await;
        if let Some(el) = doc.get_element_by_id("loading") {
            match result {
                Ok(()) => el.remove(),
                Err(e) => el.set_text_content(Some(&format!(
                    "3DFlow could not start: {} — this browser may lack WebGPU and WebGL2.",
                    e.as_string().unwrap_or_else(|| format!("{e:?}"))
                ))),
            }
        }
        web_sys::console::log_1(&JsValue::from_str(&format!(
            "3DFlow started with renderer {}",
            renderer.borrow()
        )));
    });
}
